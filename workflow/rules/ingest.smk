# ingest stage rules (filled by the ingest issue)
