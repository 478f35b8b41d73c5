# stiffness stage rules (filled by the stiffness issue)
