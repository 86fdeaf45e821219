#!/usr/bin/env python3
"""Lists the lines of the repository that speak of how the work was organised, not of pgk.

The repository's text (code, comments, docs, tests, scripts) speaks of the
project alone: a measurement states its command, commit, machine and date, never who took
it or in which sitting. This check finds the words below as whole words, in any case, in
every file `git ls-files` lists (binary files skipped). A word is allowed only inside a
quoted file name (between backticks or quotes, with a `.` or `/` in it), should one exist.
Prints `file:line: word: text` for each hit and exits 1 if there is one, 0 otherwise.
Run from the workspace root: `python3 tools/project_words.py [FILE ...]` (the files given,
or else every tracked file).
"""
import pathlib
import re
import subprocess
import sys

# Spelled in pieces so that this file does not match itself.
WORDS = [
    "sess" + "ion",
    "iss" + "ue",
    "hel" + "per",
    "age" + "nt",
    "tick" + "et",
]
PATTERN = re.compile(r"\b(" + "|".join(w + "s?" for w in WORDS) + r")\b", re.IGNORECASE)
# A quoted token that names a file: `a/b_c.md`, "x.toml", 'y/z'.
QUOTED_FILE = re.compile(r"`[^`\s]*[./][^`\s]*`|\"[^\"\s]*[./][^\"\s]*\"|'[^'\s]*[./][^'\s]*'")


def tracked_files() -> list:
    out = subprocess.run(["git", "ls-files", "-z"], capture_output=True, check=True)
    return [p for p in out.stdout.decode().split("\0") if p]


def hits(path: str) -> list:
    """(line number, word, line) for every word of `path` outside a quoted file name."""
    try:
        data = pathlib.Path(path).read_bytes()
    except (FileNotFoundError, IsADirectoryError):
        return []
    if b"\0" in data:
        return []
    text = data.decode("utf-8", errors="replace")
    found = []
    for number, line in enumerate(text.splitlines(), start=1):
        masked = QUOTED_FILE.sub(lambda m: " " * len(m.group(0)), line)
        for m in PATTERN.finditer(masked):
            found.append((number, m.group(0), line.strip()))
    return found


def main() -> int:
    files = sys.argv[1:] or tracked_files()
    count = 0
    for path in files:
        for number, word, line in hits(path):
            print(f"{path}:{number}: {word}: {line[:160]}")
            count += 1
    if count:
        print(f"{count} line(s) speak of how the work was organised, not of the project")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
