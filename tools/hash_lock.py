"""Give every pin of a lock file its hashes (``make lock`` runs it after freezing the versions).

Each pin gets the sha256 of the file pip downloads for it here (this machine's platform, from
its indexes and local wheel folders, e.g. the CPU build of torch), and of every file PyPI
publishes for that version when PyPI answers, so that an install on another platform finds
its own wheel's hash. ``make install`` then installs with ``pip --require-hashes``: a file
whose bytes differ from the lock's stops the install.

    python tools/hash_lock.py requirements.lock
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
import tempfile
import urllib.request
from pathlib import Path


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(lock: Path) -> tuple[list[str], list[tuple[str, str]]]:
    """The lock's comment lines, and its (name, version) pins without any old hashes."""
    header, found = [], []
    for line in lock.read_text().splitlines():
        if line.startswith("#"):
            header.append(line)
        elif line.strip():
            name, _, version = line.split()[0].partition("==")
            if not version:
                raise SystemExit(f"{lock}: {line!r} is not an exact pin (name==version)")
            found.append((name, version))
    return header, found


def downloaded_hashes(requirements: list[tuple[str, str]]) -> dict[str, set[str]]:
    """sha256 of the file pip downloads for each pin here, by canonical name."""
    hashes: dict[str, set[str]] = {}
    with tempfile.TemporaryDirectory() as folder:
        listing = Path(folder) / "pins.txt"
        listing.write_text("".join(f"{n}=={v}\n" for n, v in requirements))
        subprocess.run(
            [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps"]
            + ["-d", folder, "-r", str(listing)],
            check=True,
        )
        for path in Path(folder).iterdir():
            if path.name == listing.name:
                continue
            name = canonical(re.split(r"-\d", path.name, maxsplit=1)[0])
            hashes.setdefault(name, set()).add(hashlib.sha256(path.read_bytes()).hexdigest())
    return hashes


def pypi_hashes(name: str, version: str) -> set[str]:
    """sha256 of every file PyPI publishes for this version (none if it does not answer)."""
    url = f"https://pypi.org/pypi/{name}/json"  # the project's page lists every release
    try:
        with urllib.request.urlopen(url, timeout=30) as answer:
            data = json.load(answer)
    except (OSError, ValueError):
        return set()
    return {f["digests"]["sha256"] for f in data.get("releases", {}).get(version, [])}


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    lock = Path(argv[0])
    header, requirements = pins(lock)
    here = downloaded_hashes(requirements)
    lines = list(header)
    for name, version in requirements:
        local = here.get(canonical(name), set())
        if not local:
            raise SystemExit(f"pip downloaded no file for {name}=={version}")
        # a local version (torch's +cpu) is no PyPI file: only the one found here
        published = set() if "+" in version else pypi_hashes(name, version)
        hashes = sorted(local | published)
        lines.append(f"{name}=={version} " + " ".join(f"--hash=sha256:{h}" for h in hashes))
    tmp = lock.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(lock)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
