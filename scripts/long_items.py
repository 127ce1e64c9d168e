#!/usr/bin/env python3
"""Rust files and functions past a length limit (the project's limits: files over 600 lines, `fn`s over 120).

A function's length is the lines from its `fn` keyword to the brace that closes its body,
both included (doc comments and attributes above it do not count). Bodies are found by
brace matching on the source with comments, string literals (plain, byte, raw) and char
literals blanked out first, so a `{` inside a string or a `'{'` does not count; lifetimes
(`'a`) are left alone. A nested `fn` is listed on its own and also counts in its parent's
lines. `fn` items without a body (trait declarations, `extern` blocks) are skipped.

Usage: scripts/long_items.py [DIR ...] [--file-lines N] [--fn-lines N]
       (defaults: src reference/src tests, 600, 120; exit 0 always, it is a measurement)
"""
import os
import re
import sys


def blank(text):
    """Comments, strings and char literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)

    def keep_lines(s):
        return "".join(c if c == "\n" else " " for c in s)

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(keep_lines(text[i:j]))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(keep_lines(text[i:j]))
            i = j
        else:
            m = re.compile(r'b?r(#*)"').match(text, i)
            if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
                end = '"' + m.group(1)
                j = text.find(end, m.end())
                j = n if j < 0 else j + len(end)
                out.append(keep_lines(text[i:j]))
                i = j
            elif c == '"' or (c == "b" and text.startswith('b"', i)):
                j = i + (2 if c == "b" else 1)
                while j < n and text[j] != '"':
                    j += 2 if text[j] == "\\" else 1
                j += 1
                out.append(keep_lines(text[i:j]))
                i = j
            elif c == "'":
                # A char literal is 'x', '\n', '\u{..}', '\''; a lifetime has no closing quote.
                m = re.compile(r"'(\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'").match(text, i)
                if m:
                    out.append(" " * (m.end() - i))
                    i = m.end()
                else:
                    out.append(c)
                    i += 1
            else:
                out.append(c)
                i += 1
    return "".join(out)


FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")


def functions(text):
    """(name, first line, last line) of every `fn` with a body."""
    code = blank(text)
    line_of = []
    line = 1
    for ch in code:
        line_of.append(line)
        line += ch == "\n"
    found = []
    for m in FN.finditer(code):
        # The signature ends at the first `{` or `;` outside (), [] and <> of the generics;
        # `->` and `=>` are not angle brackets.
        j, paren = m.end(), 0
        while j < len(code):
            ch = code[j]
            if ch in "([":
                paren += 1
            elif ch in ")]":
                paren -= 1
            elif paren == 0 and ch in "{;":
                break
            j += 1
        if j >= len(code) or code[j] == ";":
            continue
        depth, k = 0, j
        while k < len(code):
            if code[k] == "{":
                depth += 1
            elif code[k] == "}":
                depth -= 1
                if depth == 0:
                    break
            k += 1
        found.append((m.group(1), line_of[m.start()], line_of[min(k, len(code) - 1)]))
    return found


def main():
    args = sys.argv[1:]
    limits = {"--file-lines": 600, "--fn-lines": 120}
    for flag in list(limits):
        if flag in args:
            i = args.index(flag)
            limits[flag] = int(args[i + 1])
            del args[i : i + 2]
    dirs = args or ["src", "reference/src", "tests"]
    paths = sorted(
        os.path.join(root, name)
        for d in dirs
        for root, _, names in os.walk(d)
        for name in names
        if name.endswith(".rs")
    )
    long_files, long_fns = [], []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        lines = text.count("\n") + (not text.endswith("\n"))
        if lines > limits["--file-lines"]:
            long_files.append((lines, path))
        for name, first, last in functions(text):
            length = last - first + 1
            if length > limits["--fn-lines"]:
                long_fns.append((length, f"{path}:{first}", name))
    print(f"files over {limits['--file-lines']} lines: {len(long_files)}")
    for lines, path in sorted(long_files, reverse=True):
        print(f"  {lines:5}  {path}")
    print(f"functions over {limits['--fn-lines']} lines: {len(long_fns)}")
    for length, where, name in sorted(long_fns, reverse=True):
        print(f"  {length:5}  {where}  {name}")
    print(f"({len(paths)} files read)")


if __name__ == "__main__":
    main()
