# strain stage rules (filled by the strain issue)
