"""Readers and writers: lab files in, result files out. The numeric core never does I/O."""
from vppdic.io.provenance import (atomic_path, provenance_attrs, read_provenance, sha256_file,
                                  write_dataset)
from vppdic.io.images import hash_files, list_frames, natural_key, read_frame
from vppdic.io.loadlog import read_load_log
from vppdic.io.manifest import load_manifest, validate_manifest
from vppdic.io.pressure import read_pressure_log
from vppdic.io.videogauge import read_video_gauge

__all__ = ["atomic_path", "provenance_attrs", "read_provenance", "sha256_file", "write_dataset",
           "hash_files", "list_frames", "natural_key", "read_frame", "read_load_log",
           "load_manifest", "validate_manifest", "read_pressure_log", "read_video_gauge"]
