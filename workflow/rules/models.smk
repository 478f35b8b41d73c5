# models stage rules (filled by the models issue)
