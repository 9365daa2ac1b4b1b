#!/usr/bin/env python3
"""Generates reflection code for the naostack IDL (the subset naostack uses).

Output (C++, against the fastddsgen-generated classes):
  nao_reflect.hpp / nao_reflect.cpp
    - to_json(const T&, std::string&, size_t max_elems): JSON text of any type
    - fill_pattern(T&, uint32_t seed): a deterministic, seed-dependent value for every field
    - a type table (name, TopicDataType factory, create/destroy/copy/equal/json/fill on void*)
Output (C, against the idlc-generated structs), when --c is given:
  nao_reflect_c.h / nao_reflect_c.c
    - nao_fill_pattern_<T>(T*, uint32_t seed): the same values as the C++ fill, so tests on
      either side of an interop link can check the other side's samples field by field.

The parser understands: module, const, @final, struct, members of base types, bounded
string<N>, sequence<T, N>, fixed arrays [N] (N a number or a const).

Modules beside this script: idlgen_parse.py (the parser), idlgen_cpp.py (C++ output),
idlgen_c.py (C output, --c).
"""
import sys
from pathlib import Path

# The generator's modules lie beside this script; no __pycache__ in the source tree.
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.dont_write_bytecode = True
from idlgen_c import gen_c  # noqa: E402
from idlgen_cpp import gen_cpp  # noqa: E402
from idlgen_parse import Parser, tokenize  # noqa: E402


def main():
    idl = Path(sys.argv[1])
    out_dir = Path(sys.argv[2])
    out_dir.mkdir(parents=True, exist_ok=True)
    p = Parser(tokenize(idl.read_text())).parse()
    if len(sys.argv) > 3 and sys.argv[3] == "--c":
        gen_c(p, out_dir)
    else:
        gen_cpp(p, out_dir)


if __name__ == "__main__":
    main()
