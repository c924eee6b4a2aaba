#!/usr/bin/env python3
"""The seal of a tidepile artifact, the same bytes as libs/artifact/src/seal.cpp writes.

The first 512 bytes of a tidepile HDF5 file (its HDF5 user block) hold
"tidepile-seal sha256 <64 hex digits>\\n" and NUL padding; the digest is SHA-256 of every byte
after the user block. Readers check it before libhdf5 sees the file (docs/reliability.md).

  artifact_seal.py check FILE...    exit 1 unless each FILE bears an intact seal
  artifact_seal.py reseal FILE...   seal again after an edit with h5py (tests and the fuzz batch
                                    model a buggy writer this way: structure broken, seal intact)
"""
import hashlib
import sys

USER_BLOCK_BYTES = 512
MAGIC = b"tidepile-seal sha256 "


def header_for(image: bytes) -> bytes:
    line = MAGIC + hashlib.sha256(image).hexdigest().encode() + b"\n"
    return line.ljust(USER_BLOCK_BYTES, b"\0")


def is_intact(path: str) -> bool:
    with open(path, "rb") as f:
        data = f.read()
    return data[:len(MAGIC)] == MAGIC and data[:USER_BLOCK_BYTES] == header_for(data[USER_BLOCK_BYTES:])


def reseal(path: str) -> None:
    """h5py keeps a file's user block when it edits the file; only the digest goes stale."""
    with open(path, "r+b") as f:
        data = f.read()
        if data[:len(MAGIC)] != MAGIC:
            raise SystemExit(f"{path}: no tidepile seal to renew")
        f.seek(0)
        f.write(header_for(data[USER_BLOCK_BYTES:]))


def main(argv):
    if len(argv) < 3 or argv[1] not in ("check", "reseal"):
        raise SystemExit(__doc__)
    if argv[1] == "reseal":
        for path in argv[2:]:
            reseal(path)
        return 0
    broken = [path for path in argv[2:] if not is_intact(path)]
    for path in broken:
        print(f"{path}: seal missing or broken", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
