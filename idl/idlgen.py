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
"""
import re
import sys
from pathlib import Path

BASE_CPP = {
    "float": "float", "double": "double", "boolean": "bool", "octet": "uint8_t",
    "char": "char", "short": "int16_t", "unsigned short": "uint16_t", "long": "int32_t",
    "unsigned long": "uint32_t", "long long": "int64_t", "unsigned long long": "uint64_t",
}
INTEGER = {"octet", "short", "unsigned short", "long", "unsigned long", "long long",
           "unsigned long long", "char"}


def tokenize(text):
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.findall(r"@\w+|[A-Za-z_]\w*|\d+|::|[{}<>\[\];,=()]|\S", text)


class Parser:
    def __init__(self, tokens):
        self.t = tokens
        self.i = 0
        self.consts = {}
        self.structs = []  # (name, [(type, name, dims)])

    def peek(self, k=0):
        return self.t[self.i + k] if self.i + k < len(self.t) else None

    def take(self, expect=None):
        tok = self.t[self.i]
        if expect is not None and tok != expect:
            raise SyntaxError(f"expected {expect!r}, got {tok!r} at token {self.i}")
        self.i += 1
        return tok

    def type_spec(self):
        tok = self.take()
        if tok == "unsigned":
            nxt = self.take()
            if nxt == "long" and self.peek() == "long":
                self.take()
                return "unsigned long long"
            return "unsigned " + nxt
        if tok == "long" and self.peek() == "long":
            self.take()
            return "long long"
        if tok == "string":
            bound = None
            if self.peek() == "<":
                self.take("<")
                bound = self.value()
                self.take(">")
            return ("string", bound)
        if tok == "sequence":
            self.take("<")
            inner = self.type_spec()
            bound = None
            if self.peek() == ",":
                self.take(",")
                bound = self.value()
            self.take(">")
            return ("sequence", inner, bound)
        return tok

    def value(self):
        tok = self.take()
        if tok.isdigit():
            return int(tok)
        if tok in self.consts:
            return self.consts[tok]
        raise SyntaxError(f"unknown constant {tok!r}")

    def parse(self):
        while self.peek() is not None:
            tok = self.peek()
            if tok == "module":
                self.take()
                self.take()
                self.take("{")
            elif tok == "}":
                self.take()
                if self.peek() == ";":
                    self.take()
            elif tok.startswith("@"):
                self.take()
            elif tok == "const":
                self.take()
                self.type_spec()
                name = self.take()
                self.take("=")
                self.consts[name] = self.value()
                self.take(";")
            elif tok == "struct":
                self.take()
                name = self.take()
                self.take("{")
                members = []
                while self.peek() != "}":
                    if self.peek().startswith("@"):
                        self.take()
                        continue
                    mtype = self.type_spec()
                    mname = self.take()
                    dims = []
                    while self.peek() == "[":
                        self.take("[")
                        dims.append(self.value())
                        self.take("]")
                    self.take(";")
                    members.append((mtype, mname, dims))
                self.take("}")
                self.take(";")
                self.structs.append((name, members))
            else:
                raise SyntaxError(f"unexpected token {tok!r}")
        return self


def cpp_type(t):
    if isinstance(t, tuple):
        if t[0] == "string":
            return "std::string"
        return f"std::vector<{cpp_type(t[1])}>"
    if t in BASE_CPP:
        return BASE_CPP[t]
    return f"nao::{t}"


def gen_cpp(p, out_dir):
    names = [s[0] for s in p.structs]
    has_header = {s[0]: any(m[1] == "header" for m in s[1]) for s in p.structs}
    h = ["// Generated by idl/idlgen.py from nao.idl. Do not edit.", "#pragma once",
         "#include <cstdint>", "#include <string>", "#include <string_view>", "#include <vector>",
         "#include <fastdds/dds/topic/TopicDataType.hpp>", '#include "nao.h"', "",
         "namespace nao::reflect {", "",
         "// Everything a generic tool needs to handle a topic type it knows only by name.",
         "struct TypeInfo {",
         "  const char* name;          // DDS type name, e.g. \"nao::SensorFrame\"",
         "  bool has_header;           // starts with a MessageHeader (a topic type)",
         "  size_t size;               // sizeof the C++ struct",
         "  eprosima::fastdds::dds::TopicDataType* (*make_type)();",
         "  void* (*create)();",
         "  void (*destroy)(void*);",
         "  void (*copy)(void* dst, const void* src);",
         "  bool (*equal)(const void*, const void*);",
         "  void (*to_json)(const void*, std::string& out, size_t max_elems);",
         "  void (*fill)(void*, uint32_t seed);",
         "  // Only for types with a header; null otherwise.",
         "  void (*set_header)(void*, uint64_t stamp_ns, uint32_t seq);",
         "  void (*get_header)(const void*, uint64_t& stamp_ns, uint32_t& seq);",
         "};", "",
         "const std::vector<TypeInfo>& types();",
         "const TypeInfo* find_type(std::string_view name);", ""]
    for n in names:
        h.append(f"void to_json(const nao::{n}& v, std::string& out, size_t max_elems = 64);")
        h.append(f"void fill_pattern(nao::{n}& v, uint32_t seed);")
    h += ["", "// The DDS type name of a generated type: type_name_of<nao::SensorFrame>() == \"nao::SensorFrame\".",
          "template <class T> const char* type_name_of();"]
    for n in names:
        h.append(f"template <> inline const char* type_name_of<nao::{n}>() {{ return \"nao::{n}\"; }}")
    h += ["", "// Short JSON of a sample (arrays longer than max_elems summarised).",
          "template <class T> std::string json(const T& v, size_t max_elems = 64)",
          "{", "  std::string s;", "  to_json(v, s, max_elems);", "  return s;", "}", "",
          "}  // namespace nao::reflect", ""]

    c = ["// Generated by idl/idlgen.py from nao.idl. Do not edit.", '#include "nao_reflect.hpp"',
         '#include "naoPubSubTypes.h"', "#include <cmath>", "#include <cstdio>", "",
         "namespace nao::reflect {", "namespace {", "",
         "void put(std::string& o, bool v) { o += v ? \"true\" : \"false\"; }",
         "void put(std::string& o, float v)",
         "{",
         "  if (!std::isfinite(v)) { o += \"null\"; return; }",
         "  char b[32];",
         "  std::snprintf(b, sizeof b, \"%.7g\", static_cast<double>(v));",
         "  o += b;",
         "}",
         "void put(std::string& o, double v)",
         "{",
         "  if (!std::isfinite(v)) { o += \"null\"; return; }",
         "  char b[32];",
         "  std::snprintf(b, sizeof b, \"%.15g\", v);",
         "  o += b;",
         "}",
         "template <class I> void put_int(std::string& o, I v) { o += std::to_string(v); }",
         "void put(std::string& o, uint8_t v) { put_int(o, static_cast<unsigned>(v)); }",
         "void put(std::string& o, char v) { put_int(o, static_cast<int>(v)); }",
         "void put(std::string& o, int16_t v) { put_int(o, v); }",
         "void put(std::string& o, uint16_t v) { put_int(o, v); }",
         "void put(std::string& o, int32_t v) { put_int(o, v); }",
         "void put(std::string& o, uint32_t v) { put_int(o, v); }",
         "void put(std::string& o, int64_t v) { put_int(o, v); }",
         "void put(std::string& o, uint64_t v) { put_int(o, v); }",
         "void put(std::string& o, const std::string& s)",
         "{",
         "  o += '\"';",
         "  for (unsigned char ch : s) {",
         "    if (ch == '\"' || ch == '\\\\') { o += '\\\\'; o += static_cast<char>(ch); }",
         "    else if (ch < 0x20 || ch >= 0x7f) { char b[8]; std::snprintf(b, sizeof b, \"\\\\u%04x\", ch); o += b; }",
         "    else o += static_cast<char>(ch);",
         "  }",
         "  o += '\"';",
         "}",
         "template <size_t N> void put(std::string& o, const eprosima::fastrtps::fixed_string<N>& s) { put(o, std::string(s.c_str())); }",
         "template <class T> void put(std::string& o, const T& v) { to_json(v, o, 64); }",
         "template <class C> void put_list(std::string& o, const C& c, size_t max_elems)",
         "{",
         "  if (c.size() > max_elems) {",
         "    o += \"{\\\"len\\\":\" + std::to_string(c.size()) + \"}\";",
         "    return;",
         "  }",
         "  o += '[';",
         "  bool first = true;",
         "  for (const auto& e : c) {",
         "    if (!first) o += ',';",
         "    first = false;",
         "    if constexpr (requires { to_json(e, o, max_elems); }) to_json(e, o, max_elems);",
         "    else put(o, e);",
         "  }",
         "  o += ']';",
         "}",
         "",
         "// Deterministic pattern values: every field gets a value from (seed, field index).",
         "uint32_t mix(uint32_t seed, uint32_t k)",
         "{",
         "  uint32_t x = seed * 2654435761u + k * 40503u + 0x9e3779b9u;",
         "  x ^= x >> 15; x *= 0x2c1b3c6du; x ^= x >> 12;",
         "  return x;",
         "}",
         "template <class T> T pattern_value(uint32_t seed, uint32_t k)",
         "{",
         "  const uint32_t x = mix(seed, k);",
         "  if constexpr (std::is_same_v<T, bool>) return (x & 1u) != 0;",
         "  else if constexpr (std::is_floating_point_v<T>) return static_cast<T>(x % 100000u) / T(64);",
         "  else return static_cast<T>(x);",
         "}",
         "std::string pattern_string(uint32_t seed, uint32_t k, size_t bound)",
         "{",
         "  std::string s = \"s\" + std::to_string(mix(seed, k) % 100000u) + \"_\" + std::to_string(k);",
         "  if (bound && s.size() > bound) s.resize(bound);",
         "  return s;",
         "}",
         "size_t pattern_length(uint32_t seed, uint32_t k, size_t bound)",
         "{",
         "  const size_t cap = bound ? (bound < 8 ? bound : 8) : 8;",
         "  return 1 + mix(seed, k) % cap;",
         "}",
         "", "}  // namespace", ""]

    for name, members in p.structs:
        # to_json
        c.append(f"void to_json(const nao::{name}& v, std::string& o, size_t max_elems)")
        c.append("{")
        c.append("  (void)max_elems;")
        c.append("  o += '{';")
        for idx, (mtype, mname, dims) in enumerate(members):
            sep = "," if idx else ""
            c.append(f"  o += \"{sep}\\\"{mname}\\\":\";")
            if dims or (isinstance(mtype, tuple) and mtype[0] == "sequence"):
                c.append(f"  put_list(o, v.{mname}(), max_elems);")
            else:
                c.append(f"  put(o, v.{mname}());")
        c.append("  o += '}';")
        c.append("}")
        c.append("")
        # fill
        c.append(f"void fill_pattern(nao::{name}& v, uint32_t seed)")
        c.append("{")
        c.append("  (void)seed;")
        for idx, (mtype, mname, dims) in enumerate(members):
            k = idx * 1000
            c += fill_member(f"v.{mname}()", mtype, dims, k, p)
        c.append("}")
        c.append("")

    c.append("namespace {")
    for n in names:
        c += [f"void* create_{n}() {{ return new nao::{n}(); }}",
              f"void destroy_{n}(void* p) {{ delete static_cast<nao::{n}*>(p); }}",
              f"void copy_{n}(void* d, const void* s) {{ *static_cast<nao::{n}*>(d) = *static_cast<const nao::{n}*>(s); }}",
              f"bool equal_{n}(const void* a, const void* b) {{ return *static_cast<const nao::{n}*>(a) == *static_cast<const nao::{n}*>(b); }}",
              f"void json_{n}(const void* p, std::string& o, size_t m) {{ to_json(*static_cast<const nao::{n}*>(p), o, m); }}",
              f"void fill_{n}(void* p, uint32_t seed) {{ fill_pattern(*static_cast<nao::{n}*>(p), seed); }}",
              f"eprosima::fastdds::dds::TopicDataType* make_{n}() {{ return new nao::{n}PubSubType(); }}"]
        if has_header[n]:
            c += [f"void set_header_{n}(void* p, uint64_t s, uint32_t q) {{ auto& h = static_cast<nao::{n}*>(p)->header(); h.stamp_ns(s); h.seq(q); }}",
                  f"void get_header_{n}(const void* p, uint64_t& s, uint32_t& q) {{ const auto& h = static_cast<const nao::{n}*>(p)->header(); s = h.stamp_ns(); q = h.seq(); }}"]
    c.append("}  // namespace")
    c.append("")
    c.append("const std::vector<TypeInfo>& types()")
    c.append("{")
    c.append("  static const std::vector<TypeInfo> table = {")
    for n in names:
        sh = f"set_header_{n}" if has_header[n] else "nullptr"
        gh = f"get_header_{n}" if has_header[n] else "nullptr"
        c.append(f"    {{\"nao::{n}\", {str(has_header[n]).lower()}, sizeof(nao::{n}), make_{n}, create_{n}, destroy_{n}, "
                 f"copy_{n}, equal_{n}, json_{n}, fill_{n}, {sh}, {gh}}},")
    c.append("  };")
    c.append("  return table;")
    c.append("}")
    c.append("")
    c.append("const TypeInfo* find_type(std::string_view name)")
    c.append("{")
    c.append("  for (const auto& t : types()) {")
    c.append("    if (name == t.name || (name.size() + 5 == std::string_view(t.name).size() && std::string_view(t.name).substr(5) == name)) return &t;")
    c.append("  }")
    c.append("  return nullptr;")
    c.append("}")
    c.append("")
    c.append("}  // namespace nao::reflect")
    c.append("")
    (out_dir / "nao_reflect.hpp").write_text("\n".join(h))
    (out_dir / "nao_reflect.cpp").write_text("\n".join(c))


def fill_member(ref, mtype, dims, k, p):
    """C++ statements giving field `ref` a pattern value from key k."""
    out = []
    if dims:
        inner_t = cpp_type(mtype)
        n = 1
        for d in dims:
            n *= d
        if len(dims) > 1:
            raise SyntaxError("multi-dimensional arrays are not used in naostack IDL")
        out.append(f"  for (size_t i = 0; i < {dims[0]}; ++i) {{")
        out += ["  " + s for s in fill_scalar(f"{ref}[i]", mtype, f"{k} + static_cast<uint32_t>(i)", p)]
        out.append("  }")
        _ = inner_t
        return out
    if isinstance(mtype, tuple) and mtype[0] == "sequence":
        bound = mtype[2] or 0
        out.append("  {")
        out.append(f"    const size_t n = pattern_length(seed, {k}, {bound});")
        out.append(f"    {ref}.resize(n);")
        out.append("    for (size_t i = 0; i < n; ++i) {")
        out += ["    " + s for s in fill_scalar(f"{ref}[i]", mtype[1], f"{k} + 1 + static_cast<uint32_t>(i)", p)]
        out.append("    }")
        out.append("  }")
        return out
    return fill_scalar(ref, mtype, str(k), p)


def fill_scalar(ref, mtype, key, p):
    if isinstance(mtype, tuple) and mtype[0] == "string":
        return [f"  {ref} = pattern_string(seed, {key}, {mtype[1] or 0});"]
    if isinstance(mtype, tuple):
        raise SyntaxError("nested sequences are not used in naostack IDL")
    if mtype in BASE_CPP:
        return [f"  {ref} = pattern_value<{BASE_CPP[mtype]}>(seed, {key});"]
    return [f"  fill_pattern({ref}, seed + ({key}));"]


BASE_C = {
    "float": "float", "double": "double", "boolean": "bool", "octet": "uint8_t",
    "char": "char", "short": "int16_t", "unsigned short": "uint16_t", "long": "int32_t",
    "unsigned long": "uint32_t", "long long": "int64_t", "unsigned long long": "uint64_t",
}


def gen_c(p, out_dir):
    """C pattern fill, equality and a type table for the idlc-generated structs (Cyclone DDS)."""
    names = [s[0] for s in p.structs]
    has_header = {s[0]: any(m[1] == "header" for m in s[1]) for s in p.structs}
    h = ["/* Generated by idl/idlgen.py from nao.idl. Do not edit. */", "#ifndef NAO_REFLECT_C_H",
         "#define NAO_REFLECT_C_H", "#include <stdbool.h>", "#include <stdint.h>", '#include "nao.h"',
         "#ifdef __cplusplus", 'extern "C" {', "#endif", "",
         "typedef struct nao_c_type_info {",
         "  const char* name;                 /* DDS type name, \"nao::SensorFrame\" */",
         "  const dds_topic_descriptor_t* descriptor;",
         "  uint32_t size;",
         "  bool has_header;",
         "  void (*fill)(void* sample, uint32_t seed);   /* allocates sequences with dds_alloc */",
         "  bool (*equal)(const void* a, const void* b);",
         "  struct nao_MessageHeader* (*header)(void* sample);",
         "  /* JSON text of a sample into out (at most cap bytes, always terminated); arrays longer",
         "     than max_elems are summarised as {\"len\":n}. Returns the length written. */",
         "  size_t (*to_json)(const void* sample, char* out, size_t cap, size_t max_elems);",
         "} nao_c_type_info;", "",
         "const nao_c_type_info* nao_c_find_type(const char* name);",
         "const nao_c_type_info* nao_c_types(uint32_t* count);", ""]
    for n in names:
        h.append(f"void nao_fill_pattern_{n}(nao_{n}* v, uint32_t seed);")
        h.append(f"bool nao_equal_{n}(const nao_{n}* a, const nao_{n}* b);")
    h += ["", "#ifdef __cplusplus", "}", "#endif", "#endif", ""]

    c = ["/* Generated by idl/idlgen.py from nao.idl. Do not edit. */", '#include "nao_reflect_c.h"',
         "#include <stdio.h>", "#include <string.h>", "#include <dds/dds.h>", "",
         "/* The same pattern as the C++ fill_pattern (nao_reflect.cpp): both sides of an interop link",
         "   can check each other's samples field by field. */",
         "static uint32_t mix(uint32_t seed, uint32_t k)",
         "{",
         "  uint32_t x = seed * 2654435761u + k * 40503u + 0x9e3779b9u;",
         "  x ^= x >> 15; x *= 0x2c1b3c6du; x ^= x >> 12;",
         "  return x;",
         "}",
         "static float pv_float(uint32_t s, uint32_t k) { return (float)(mix(s, k) % 100000u) / 64.0f; }",
         "static double pv_double(uint32_t s, uint32_t k) { return (double)(mix(s, k) % 100000u) / 64.0; }",
         "static bool pv_bool(uint32_t s, uint32_t k) { return (mix(s, k) & 1u) != 0; }",
         "static void pv_string(char* out, size_t cap, uint32_t s, uint32_t k)",
         "{",
         "  char b[64];",
         "  snprintf(b, sizeof b, \"s%u_%u\", mix(s, k) % 100000u, k);",
         "  strncpy(out, b, cap - 1);",
         "  out[cap - 1] = 0;",
         "}",
         "static uint32_t pv_length(uint32_t s, uint32_t k, uint32_t bound)",
         "{",
         "  uint32_t cap = bound ? (bound < 8 ? bound : 8) : 8;",
         "  return 1 + mix(s, k) % cap;",
         "}",
         "static bool feq(float a, float b) { return a == b || (a != a && b != b); }",
         "static bool deq(double a, double b) { return a == b || (a != a && b != b); }",
         ""]
    # prototypes so structs can reference each other in any order
    for n in names:
        c.append(f"void nao_fill_pattern_{n}(nao_{n}* v, uint32_t seed);")
    c.append("")

    def scalar_fill(ref, t, key):
        if isinstance(t, tuple) and t[0] == "string":
            return [f"  pv_string({ref}, sizeof({ref}), seed, {key});"]
        if t == "float":
            return [f"  {ref} = pv_float(seed, {key});"]
        if t == "double":
            return [f"  {ref} = pv_double(seed, {key});"]
        if t == "boolean":
            return [f"  {ref} = pv_bool(seed, {key});"]
        if t in BASE_C:
            return [f"  {ref} = ({BASE_C[t]})mix(seed, {key});"]
        return [f"  nao_fill_pattern_{t}(&{ref}, seed + ({key}));"]

    def scalar_eq(a, b, t):
        if isinstance(t, tuple) and t[0] == "string":
            return f"strcmp({a}, {b}) == 0"
        if t == "float":
            return f"feq({a}, {b})"
        if t == "double":
            return f"deq({a}, {b})"
        if t in BASE_C:
            return f"{a} == {b}"
        return f"nao_equal_{t}(&{a}, &{b})"

    for name, members in p.structs:
        c.append(f"void nao_fill_pattern_{name}(nao_{name}* v, uint32_t seed)")
        c.append("{")
        c.append("  (void)seed;")
        for idx, (mtype, mname, dims) in enumerate(members):
            k = idx * 1000
            ref = f"v->{mname}"
            if dims:
                c.append(f"  for (uint32_t i = 0; i < {dims[0]}u; ++i) {{")
                c += ["  " + x for x in scalar_fill(f"{ref}[i]", mtype, f"{k}u + i")]
                c.append("  }")
            elif isinstance(mtype, tuple) and mtype[0] == "sequence":
                bound = mtype[2] or 0
                c.append("  {")
                c.append(f"    uint32_t n = pv_length(seed, {k}u, {bound}u);")
                c.append(f"    {ref}._buffer = dds_alloc(n * sizeof(*{ref}._buffer));")
                c.append(f"    memset({ref}._buffer, 0, n * sizeof(*{ref}._buffer));")
                c.append(f"    {ref}._length = n;")
                c.append(f"    {ref}._maximum = n;")
                c.append(f"    {ref}._release = true;")
                c.append("    for (uint32_t i = 0; i < n; ++i) {")
                c += ["    " + x for x in scalar_fill(f"{ref}._buffer[i]", mtype[1], f"{k}u + 1u + i")]
                c.append("    }")
                c.append("  }")
            else:
                c += scalar_fill(ref, mtype, f"{k}u")
        c.append("}")
        c.append("")
        c.append(f"bool nao_equal_{name}(const nao_{name}* a, const nao_{name}* b)")
        c.append("{")
        for mtype, mname, dims in members:
            if dims:
                c.append(f"  for (uint32_t i = 0; i < {dims[0]}u; ++i) {{")
                c.append(f"    if (!({scalar_eq(f'a->{mname}[i]', f'b->{mname}[i]', mtype)})) return false;")
                c.append("  }")
            elif isinstance(mtype, tuple) and mtype[0] == "sequence":
                c.append(f"  if (a->{mname}._length != b->{mname}._length) return false;")
                c.append(f"  for (uint32_t i = 0; i < a->{mname}._length; ++i) {{")
                c.append(f"    if (!({scalar_eq(f'a->{mname}._buffer[i]', f'b->{mname}._buffer[i]', mtype[1])})) return false;")
                c.append("  }")
            else:
                c.append(f"  if (!({scalar_eq(f'a->{mname}', f'b->{mname}', mtype)})) return false;")
        c.append("  return true;")
        c.append("}")
        c.append("")

    # JSON printers
    c.append("typedef struct jbuf { char* p; size_t cap; size_t n; } jbuf;")
    c.append("static void jput(jbuf* b, const char* s)")
    c.append("{")
    c.append("  size_t l = strlen(s);")
    c.append("  if (b->n + l + 1 > b->cap) l = b->cap > b->n + 1 ? b->cap - b->n - 1 : 0;")
    c.append("  memcpy(b->p + b->n, s, l);")
    c.append("  b->n += l;")
    c.append("  b->p[b->n] = 0;")
    c.append("}")
    c.append("static void jf(jbuf* b, double v)")
    c.append("{")
    c.append("  char t[40];")
    c.append("  if (v != v || v > 1e300 || v < -1e300) { jput(b, \"null\"); return; }")
    c.append("  snprintf(t, sizeof t, \"%.7g\", v);")
    c.append("  jput(b, t);")
    c.append("}")
    c.append("static void ji(jbuf* b, long long v) { char t[32]; snprintf(t, sizeof t, \"%lld\", v); jput(b, t); }")
    c.append("static void ju(jbuf* b, unsigned long long v) { char t[32]; snprintf(t, sizeof t, \"%llu\", v); jput(b, t); }")
    c.append("static void js(jbuf* b, const char* s)")
    c.append("{")
    c.append("  jput(b, \"\\\"\");")
    c.append("  for (; *s; ++s) {")
    c.append("    char t[8];")
    c.append("    unsigned char ch = (unsigned char)*s;")
    c.append("    if (ch == '\"' || ch == '\\\\') { t[0] = '\\\\'; t[1] = (char)ch; t[2] = 0; }")
    c.append("    else if (ch < 0x20 || ch >= 0x7f) snprintf(t, sizeof t, \"\\\\u%04x\", ch);")
    c.append("    else { t[0] = (char)ch; t[1] = 0; }")
    c.append("    jput(b, t);")
    c.append("  }")
    c.append("  jput(b, \"\\\"\");")
    c.append("}")
    for n in names:
        c.append(f"static void json_{n}(jbuf* b, const nao_{n}* v, size_t max_elems);")

    def jscalar(ref, t):
        if isinstance(t, tuple) and t[0] == "string":
            return f"js(b, {ref});"
        if t in ("float", "double"):
            return f"jf(b, {ref});"
        if t == "boolean":
            return f"jput(b, {ref} ? \"true\" : \"false\");"
        if t in ("unsigned short", "unsigned long", "unsigned long long", "octet"):
            return f"ju(b, {ref});"
        if t in BASE_C:
            return f"ji(b, {ref});"
        return f"json_{t}(b, &{ref}, max_elems);"

    for name, members in p.structs:
        c.append(f"static void json_{name}(jbuf* b, const nao_{name}* v, size_t max_elems)")
        c.append("{")
        c.append("  (void)max_elems;")
        c.append("  jput(b, \"{\");")
        for idx, (mtype, mname, dims) in enumerate(members):
            sep = "," if idx else ""
            c.append(f"  jput(b, \"{sep}\\\"{mname}\\\":\");")
            if dims or (isinstance(mtype, tuple) and mtype[0] == "sequence"):
                if dims:
                    length = f"{dims[0]}u"
                    elem = f"v->{mname}[i]"
                    et = mtype
                else:
                    length = f"v->{mname}._length"
                    elem = f"v->{mname}._buffer[i]"
                    et = mtype[1]
                c.append(f"  if ({length} > max_elems) {{ jput(b, \"{{\\\"len\\\":\"); ju(b, {length}); jput(b, \"}}\"); }}")
                c.append("  else {")
                c.append("    jput(b, \"[\");")
                c.append(f"    for (uint32_t i = 0; i < {length}; ++i) {{")
                c.append("      if (i) jput(b, \",\");")
                c.append(f"      {jscalar(elem, et)}")
                c.append("    }")
                c.append("    jput(b, \"]\");")
                c.append("  }")
            else:
                c.append(f"  {jscalar('v->' + mname, mtype)}")
        c.append("  jput(b, \"}\");")
        c.append("}")
        c.append(f"static size_t to_json_{name}(const void* p, char* out, size_t cap, size_t m)")
        c.append("{")
        c.append("  jbuf b = {out, cap, 0};")
        c.append("  if (cap) out[0] = 0;")
        c.append(f"  json_{name}(&b, (const nao_{name}*)p, m);")
        c.append("  return b.n;")
        c.append("}")
    c.append("")
    for n in names:
        c.append(f"static void fill_{n}(void* p, uint32_t s) {{ nao_fill_pattern_{n}((nao_{n}*)p, s); }}")
        c.append(f"static bool equal_{n}(const void* a, const void* b) {{ return nao_equal_{n}((const nao_{n}*)a, (const nao_{n}*)b); }}")
        if has_header[n]:
            c.append(f"static struct nao_MessageHeader* header_{n}(void* p) {{ return &((nao_{n}*)p)->header; }}")
    c.append("")
    c.append("static const nao_c_type_info table[] = {")
    for n in names:
        hd = f"header_{n}" if has_header[n] else "NULL"
        c.append(f"  {{\"nao::{n}\", &nao_{n}_desc, sizeof(nao_{n}), {str(has_header[n]).lower()}, fill_{n}, equal_{n}, {hd}, to_json_{n}}},")
    c.append("};")
    c.append("")
    c.append("const nao_c_type_info* nao_c_types(uint32_t* count)")
    c.append("{")
    c.append("  *count = sizeof table / sizeof table[0];")
    c.append("  return table;")
    c.append("}")
    c.append("")
    c.append("const nao_c_type_info* nao_c_find_type(const char* name)")
    c.append("{")
    c.append("  for (size_t i = 0; i < sizeof table / sizeof table[0]; ++i) {")
    c.append("    if (strcmp(table[i].name, name) == 0) return &table[i];")
    c.append("  }")
    c.append("  return NULL;")
    c.append("}")
    c.append("")
    (out_dir / "nao_reflect_c.h").write_text("\n".join(h))
    (out_dir / "nao_reflect_c.c").write_text("\n".join(c))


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
