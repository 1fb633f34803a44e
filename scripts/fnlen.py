#!/usr/bin/env python3
"""List Rust functions longer than N lines: `python3 scripts/fnlen.py 100 crates/cli/src/*.rs` (brace matching; braces in strings, chars and comments are skipped roughly). Exits 1 if it lists any."""
import re, sys
N = int(sys.argv[1]); files = sys.argv[2:]
fnre = re.compile(r'^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)')
def strip(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split('//')[0]
found = 0
for f in files:
    lines = open(f).read().split('\n')
    in_tests = None
    i = 0
    while i < len(lines):
        m = fnre.match(lines[i])
        if m:
            depth = 0; started = False; j = i; par = 0
            while j < len(lines):
                s = strip(lines[j])
                if not started:
                    # a declaration without a body ends at a `;` outside (), [] and <>
                    # (`[f64; 6]` in an argument list is not the end)
                    for ch in s:
                        if ch in '([': par += 1
                        elif ch in ')]': par -= 1
                        elif ch == ';' and par == 0 and '{' not in s: break
                    else:
                        ch = None
                    if ch == ';': break
                depth += s.count('{') - s.count('}')
                if '{' in s: started = True
                if started and depth <= 0: break
                j += 1
            n = j - i + 1
            if started and n > N:
                print(f"{n:5d} {f}:{i+1} {m.group(6)}")
                found += 1
            i += 1
        else:
            i += 1
sys.exit(1 if found else 0)
