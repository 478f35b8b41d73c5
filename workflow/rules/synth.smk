# synth stage rules (filled by the synth issue)
