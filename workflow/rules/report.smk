# report stage rules (filled by the report issue)
