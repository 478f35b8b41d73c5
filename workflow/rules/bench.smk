# bench stage rules (filled by the bench issue)
