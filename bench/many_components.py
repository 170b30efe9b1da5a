#!/usr/bin/env python3
"""Write a model of N components for timing `vtm check` (name lookups must stay O(1)).

usage: many_components.py N > many_N.yaml

A chain of N/2 thermal masses m0..m{k-1} joined by conductors g1..g{k-1} to the one
before, and the first to an ambient fixed temperature by g0: N components in all
(N even, N >= 4). Each conductor names two components, so building resolves 2 names
per conductor; a linear lookup makes `vtm check` quadratic in N.
"""
import sys


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    k = max(n // 2 - 1, 1)
    out = ["vtm: 1", f"name: many_{n}", "components:",
           '  amb: {type: fixed_temperature, T: "20 degC"}']
    for i in range(k):
        out.append(f'  m{i}: {{type: thermal_mass, C: "1 kJ/K", T0: "{20 + i % 50} degC"}}')
        prev = "amb" if i == 0 else f"m{i - 1}"
        out.append(f'  g{i}: {{type: conductor, a: {prev}, b: m{i}, G: "1 W/K"}}')
    out.append("simulation: {stop: 1 s}")
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
