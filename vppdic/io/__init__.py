"""Readers and writers: lab files in, result files out. The numeric core never does I/O."""
from vppdic.io.provenance import (atomic_path, provenance_attrs, read_provenance, sha256_file,
                                  write_dataset)

__all__ = ["atomic_path", "provenance_attrs", "read_provenance", "sha256_file", "write_dataset"]
