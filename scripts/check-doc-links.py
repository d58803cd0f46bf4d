#!/usr/bin/env python3
"""Checks the relative links of README.md and docs/*.md: every target file exists, and every
#anchor names a heading of its file (GitHub's rule: lower case, punctuation dropped, spaces to
hyphens). Links into code blocks and absolute URLs are ignored. Exit 1 on a broken link."""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading):
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)  # drops punctuation, keeps letters, digits, _ and -
    return s.replace(" ", "-")


def headings_and_links(path):
    anchors, links, fence = set(), [], False
    counts = {}
    for number, line in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
        if line.startswith("```"):
            fence = not fence
            continue
        if fence:
            continue
        m = re.match(r"#{1,6} (.*)", line)
        if m:
            base = slug(m.group(1))
            n = counts.get(base, 0)
            counts[base] = n + 1
            anchors.add(base if n == 0 else f"{base}-{n}")
        for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
            links.append((number, target))
    return anchors, links


def main():
    files = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
    anchors = {}
    broken = 0
    checked = 0
    for f in files:
        anchors[f.resolve()], _ = headings_and_links(f)
    for f in files:
        _, links = headings_and_links(f)
        for number, target in links:
            if re.match(r"[a-z]+:", target):
                continue  # http:, https:, mailto:
            checked += 1
            path, _, anchor = target.partition("#")
            dest = (f.parent / path).resolve() if path else f.resolve()
            where = f"{f.relative_to(ROOT)}:{number}: {target}"
            if not dest.exists():
                print(f"{where}: no such file")
                broken += 1
                continue
            if anchor:
                if dest.suffix != ".md":
                    print(f"{where}: an anchor into a file that is not Markdown")
                    broken += 1
                    continue
                if dest not in anchors:
                    anchors[dest], _ = headings_and_links(dest)
                if anchor not in anchors[dest]:
                    print(f"{where}: no heading '#{anchor}' in {dest.relative_to(ROOT)}")
                    broken += 1
    print(f"{checked} relative links in {len(files)} files, {broken} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
