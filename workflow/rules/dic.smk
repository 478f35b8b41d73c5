# dic stage rules (filled by the dic issue)
