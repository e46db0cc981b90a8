#!/usr/bin/env python3
"""The bus's C++ message types, generated from idl/riderless.idl at build time.

The IDL is the one description of every message: this script turns it into
riderless/bus/messages.h, which holds

  - one plain C++ struct per IDL struct (fixed-size strings inline, so State, Command and
    Health cross the 10 ms path without allocating), with the IDL's comments and
    @default values;
  - RIDERLESS_BUS_MESSAGES(X): X(Type) for every struct, and RIDERLESS_BUS_FIELDS_<Type>(X):
    X(field) for each of its members, in IDL order. Both backends' converters and the
    Participant's per-type methods iterate these, so they never name a field or a type;
  - Fields<Type>::kAll: the members as (name, pointer to member) for code that needs
    reflection in C++ (the tests' reference samples, the field-by-field round-trip test).

It reads the subset of IDL 4 that riderless.idl uses (modules, enums, structs of primitive,
string, string<N> and enum members, @key, @final, @default) and stops with the file, line
and what it did not understand on anything else, so that the IDL cannot silently drift
from what the C++ side can carry.

Usage: gen_messages.py <riderless.idl> <output messages.h>
"""

import os
import re
import sys

PRIMITIVES = {
    "boolean": "bool",
    "octet": "std::uint8_t",
    "short": "std::int16_t",
    "unsigned short": "std::uint16_t",
    "long": "std::int32_t",
    "unsigned long": "std::uint32_t",
    "long long": "std::int64_t",
    "unsigned long long": "std::uint64_t",
    "float": "float",
    "double": "double",
}


class IdlError(Exception):
    pass


class Member:
    def __init__(self, name, idl_type, cpp_type, default, key, comment, line):
        self.name, self.idl_type, self.cpp_type = name, idl_type, cpp_type
        self.default, self.key, self.comment, self.line = default, key, comment, line


class Struct:
    def __init__(self, name, scope, comment):
        self.name, self.scope, self.comment = name, scope, comment
        self.members = []


class Enum:
    def __init__(self, name, scope, enumerators, comment):
        self.name, self.scope, self.enumerators, self.comment = name, scope, enumerators, comment

    def suffixes(self):
        """HEALTH_OK, HEALTH_WARN → OK, WARN: without the enumerators' common prefix."""
        prefix = os.path.commonprefix(self.enumerators)
        prefix = prefix[: prefix.rfind("_") + 1] if "_" in prefix else ""
        return [e[len(prefix):] for e in self.enumerators]

    def cpp_names(self):
        """OK, WARN → kOk, kWarn."""
        return ["k" + "".join(w[:1].upper() + w[1:].lower() for w in s.split("_"))
                for s in self.suffixes()]


def parse(path):
    """Returns (enums, structs) in IDL order."""
    lines = open(path, encoding="utf-8").read().split("\n")
    enums, structs, scope = [], [], []
    pending_comment, annotations, current = [], [], None
    for lineno, raw in enumerate(lines, 1):
        where = f"{path}:{lineno}"
        code, _, comment = raw.partition("//")
        code, comment = code.strip(), comment.strip()
        if not code:
            if comment and current is None:
                pending_comment.append(comment)
            elif not comment and current is None:
                pending_comment = []
            if comment and current is not None:
                pending_comment.append(comment)
            continue
        while code.startswith("@"):
            m = re.match(r"@(\w+)(\(([^)]*)\))?\s*", code)
            if not m:
                raise IdlError(f"{where}: cannot read the annotation in '{raw.strip()}'")
            annotations.append((m.group(1), m.group(3)))
            code = code[m.end():]
        if not code:
            continue
        m = re.fullmatch(r"module\s+(\w+)\s*\{", code)
        if m:
            scope.append(m.group(1))
            pending_comment, annotations = [], []
            continue
        if re.fullmatch(r"\}\s*;", code):
            if current is not None:
                structs.append(current)
                current = None
            elif scope:
                scope.pop()
            else:
                raise IdlError(f"{where}: '}}' closes nothing")
            pending_comment, annotations = [], []
            continue
        m = re.fullmatch(r"enum\s+(\w+)\s*\{([^}]*)\}\s*;", code)
        if m:
            names = [e.strip() for e in m.group(2).split(",") if e.strip()]
            enums.append(Enum(m.group(1), list(scope), names, " ".join(pending_comment)))
            pending_comment, annotations = [], []
            continue
        m = re.fullmatch(r"struct\s+(\w+)\s*\{", code)
        if m:
            if current is not None:
                raise IdlError(f"{where}: nested structs are not supported")
            unknown = [a for a, _ in annotations if a not in ("final",)]
            if unknown:
                raise IdlError(f"{where}: struct annotation @{unknown[0]} is not supported")
            current = Struct(m.group(1), list(scope), " ".join(pending_comment))
            pending_comment, annotations = [], []
            continue
        m = re.fullmatch(r"([\w\s<>]+?)\s+(\w+)\s*;", code)
        if m and current is not None:
            current.members.append(
                member(m.group(1).split(), m.group(2), annotations, pending_comment + [comment],
                       enums, where))
            pending_comment, annotations = [], []
            continue
        raise IdlError(f"{where}: cannot read '{raw.strip()}' (gen_messages.py reads modules, "
                       "enums and structs of primitive, string, string<N> and enum members)")
    if current is not None or scope:
        raise IdlError(f"{path}: unclosed struct or module at the end of the file")
    return enums, structs


def member(type_words, name, annotations, comments, enums, where):
    idl_type = " ".join(type_words)
    key, default = False, None
    for a, arg in annotations:
        if a == "key":
            key = True
        elif a == "default":
            default = arg.strip()
        else:
            raise IdlError(f"{where}: member annotation @{a} is not supported")
    m = re.fullmatch(r"string\s*<\s*(\d+)\s*>", idl_type)
    enum = next((e for e in enums if e.name == idl_type), None)
    if idl_type in PRIMITIVES:
        cpp = PRIMITIVES[idl_type]
        if default is None:
            default = "false" if cpp == "bool" else "0"
        elif cpp == "bool":
            default = default.lower()
    elif m:
        cpp = f"BoundedString<{m.group(1)}>"
    elif idl_type == "string":
        cpp = "std::string"
    elif enum is not None:
        cpp = enum.name
        names = enum.cpp_names()
        default = f"{enum.name}::{names[enum.enumerators.index(default) if default else 0]}"
    else:
        raise IdlError(f"{where}: member type '{idl_type}' is not supported")
    if default is not None and cpp.startswith(("BoundedString", "std::string")):
        raise IdlError(f"{where}: @default on a string is not supported")
    comment = " ".join(c for c in comments if c)
    return Member(name, idl_type, cpp, default, key, comment, where)


def render(enums, structs, idl_path):
    out = []
    w = out.append
    w("#pragma once")
    w("")
    w("/// @file")
    w(f"/// GENERATED from {os.path.basename(idl_path)} by idl/gen_messages.py at build time: edit")
    w("/// the IDL, not this file. The bus's message types as plain C++ values, field by field as")
    w("/// in the IDL (the source of truth for meaning, units and signs), with the lists of types")
    w("/// and fields that both backends' converters iterate.")
    w("")
    w("#include <cstdint>")
    w("#include <string>")
    w("#include <string_view>")
    w("#include <tuple>")
    w("")
    w('#include "riderless/bus/bounded_string.h"')
    w("")
    w("namespace riderless::bus {")
    w("")
    for e in enums:
        if e.comment:
            w(f"/// {e.comment}")
        values = ", ".join(f"{n} = {i}" for i, n in enumerate(e.cpp_names()))
        w(f"enum class {e.name} : std::uint8_t {{ {values} }};")
        w(f"/// \"{e.suffixes()[0]}\", ...: the IDL's enumerators without their common prefix.")
        w(f"inline std::string_view ToString({e.name} value) {{")
        w("  switch (value) {")
        for name, suffix in zip(e.cpp_names(), e.suffixes()):
            w(f'    case {e.name}::{name}: return "{suffix}";')
        w("  }")
        w('  return "?";')
        w("}")
        w("")
    for s in structs:
        w(f"/// {'::'.join(s.scope + [s.name])}" + (f": {s.comment}" if s.comment else ""))
        w(f"struct {s.name} {{")
        for m in s.members:
            init = f" = {m.default}" if m.default is not None else ""
            doc = f"  ///< {m.comment}" if m.comment else ""
            w(f"  {m.cpp_type} {m.name}{init};{doc}")
        w(f"  bool operator==(const {s.name}&) const = default;")
        w("};")
        w("")
    w("/// EnumCount<E>::value: how many enumerators E has.")
    w("template <typename E>")
    w("struct EnumCount;")
    for e in enums:
        w(f"template <>\nstruct EnumCount<{e.name}> {{\n  static constexpr int value = {len(e.enumerators)};\n}};")
    w("")
    w(f"inline constexpr int kMessageTypeCount = {len(structs)};")
    w("/// Every message type, in IDL order, as a type list.")
    w("using AllMessages = std::tuple<" + ", ".join(s.name for s in structs) + ">;")
    w("/// X(Type) for every message type, in IDL order.")
    w("#define RIDERLESS_BUS_MESSAGES(X) " + " ".join(f"X({s.name})" for s in structs))
    w("")
    w("/// X(field) for every member of each message type, in IDL order.")
    for s in structs:
        w(f"#define RIDERLESS_BUS_FIELDS_{s.name}(X) " + " ".join(f"X({m.name})" for m in s.members))
    w("")
    w("/// One member of a message: its IDL name, a pointer to it, whether it is the key.")
    w("template <typename M, typename T>")
    w("struct Field {")
    w("  std::string_view name;")
    w("  T M::*member;")
    w("  bool key;")
    w("};")
    w("")
    w("/// Fields<T>::kAll: the members of T in IDL order; Fields<T>::kTypeName: its IDL name.")
    w("template <typename M>")
    w("struct Fields;")
    for s in structs:
        w("template <>")
        w(f"struct Fields<{s.name}> {{")
        w(f'  static constexpr std::string_view kTypeName = "{"::".join(s.scope + [s.name])}";')
        w("  static constexpr auto kAll = std::make_tuple(")
        items = [f'      Field<{s.name}, {m.cpp_type}>{{"{m.name}", &{s.name}::{m.name}, '
                 f'{"true" if m.key else "false"}}}' for m in s.members]
        w(",\n".join(items) + ");")
        w("};")
    w("")
    w("}  // namespace riderless::bus")
    w("")
    return "\n".join(out)


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    idl_path, out_path = argv[1], argv[2]
    try:
        enums, structs = parse(idl_path)
        for s in structs:
            if not s.members or not s.members[0].key:
                raise IdlError(f"{idl_path}: {s.name}'s first member must be its @key "
                               "(the Fast DDS bicycle filter reads it at offset 4)")
        text = render(enums, structs, idl_path)
    except (IdlError, OSError) as e:
        sys.stderr.write(f"gen_messages.py: {e}\n")
        return 1
    os.makedirs(os.path.dirname(out_path) or ".", exist_ok=True)
    with open(out_path + ".tmp", "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(out_path + ".tmp", out_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
