#!/usr/bin/env python3
"""The house's shape rules (#17, #25): no source file over 600 lines, no function over 100
lines outside tests; the top level as the design card draws it (docs/style.md); vendor DDS
headers only inside the bus. Prints each offender; exits 1 if any.

Functions are found the way a reader skims: a line that opens a brace after a parameter list
(`name(...) ... {`), the body up to its matching brace. Good enough for this codebase's
clang-format style; lambdas and nested blocks count toward the function that holds them."""
import os
import re
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 100
SOURCE = (".h", ".cc", ".c", ".cpp", ".hpp", ".py", ".sh", ".js", ".cmake")
SKIP_DIRS = {"build", "build-asan", "build-fuzz", ".git", "node_modules", "Testing"}
# The design card's nine entries, then the domain, the tools and the project's furniture
# (README.md's layout table says what each holds). Anything else at the top is a finding.
TOP_LEVEL = {"CMakeLists.txt", "idl", "services", "plant", "controller", "monitor", "tests",
             "deploy", "README.md",
             "gains", "model", "board", "bench", "tools", "fuzz", "docs", "cmake"}
# Vendor headers: the bus's backends; the bench's raw-API floors and the stock-tool test, whose
# point is the vendor without the bus.
VENDOR_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](fastdds/|fastrtps/|dds/dds\.h|dds/ddsc/)')
VENDOR_ALLOWED = ("services/bus/src/", "bench/raw/", "tests/stock_cyclone_subscriber.c",
                  "tests/stock_cyclone_intruder.c")
NOT_A_FUNCTION = re.compile(r"^\s*(if|for|while|switch|catch|do|else|namespace|class|struct|enum|union|extern|return|case)\b")
SIGNATURE_END = re.compile(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(final)?\s*(->\s*[\w:<>, ]+)?\s*(try)?\s*\{\s*$")


def is_test(path):
    base = os.path.basename(path)
    return base.endswith("_test.cc") or path.startswith("tests" + os.sep) or "/tests/" in path


def strip(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    # Runs of blanks as one, none at the end: SIGNATURE_END's optional parts each allow blanks,
    # and over a long run of them (code aligned to a trailing comment) the match took seconds.
    code = line.split("//", 1)[0]
    lead = len(code) - len(code.lstrip())
    return code[:lead] + re.sub(r"\s+", " ", code[lead:]).rstrip()


def long_functions(path, lines):
    out = []
    i = 0
    def indent(k):
        return len(lines[k]) - len(lines[k].lstrip())

    while i < len(lines):
        code = strip(lines[i])
        start = i
        # A signature over several lines: back to its first line (no statement ends between).
        while (start > 0 and i - start < 8 and lines[start].strip() and indent(start) > 2
               and not strip(lines[start - 1]).rstrip().endswith((";", "{", "}", ":"))
               and strip(lines[start - 1]).strip()):
            start -= 1
        first = strip(lines[start])
        if (SIGNATURE_END.search(code) and indent(start) <= 2 and "(" in first
                and not NOT_A_FUNCTION.match(first) and "=" not in first.split("(")[0]):
            depth = 0
            for j in range(i, len(lines)):
                c = strip(lines[j])
                depth += c.count("{") - c.count("}")
                if depth <= 0:
                    break
            length = j - start + 1
            if length > MAX_FUNCTION_LINES:
                out.append((start + 1, length, first.strip()))
            i = j + 1
            continue
        i += 1
    return out


def top_level(top):
    out = []
    for name in sorted(os.listdir(top)):
        if name.startswith(".") or name.startswith("build") or name in TOP_LEVEL:
            continue
        out.append(f"{name}: not an entry of the top level (the card, README.md's layout): "
                   "move it under the folder it belongs to")
    return out


def main(top):
    bad = 0
    for problem in top_level(top):
        print(problem)
        bad += 1
    for root, dirs, files in os.walk(top):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("build"))
        for f in sorted(files):
            if not f.endswith(SOURCE):
                continue
            path = os.path.join(root, f)
            rel = os.path.relpath(path, top)
            with open(path, encoding="utf-8", errors="replace") as fh:
                lines = fh.read().splitlines()
            if (rel.endswith((".h", ".cc", ".c", ".cpp", ".hpp"))
                    and not rel.startswith(VENDOR_ALLOWED)
                    and any(VENDOR_INCLUDE.match(l) for l in lines)):
                print(f"{rel}: includes a vendor DDS header: only services/bus/src/ may "
                      "(use riderless/bus/bus.h)")
                bad += 1
            if len(lines) > MAX_FILE_LINES:
                print(f"{rel}: {len(lines)} lines (limit {MAX_FILE_LINES}): split it by concept")
                bad += 1
            if rel.endswith((".h", ".cc", ".c", ".cpp", ".hpp")) and not is_test(rel):
                for line, length, sig in long_functions(rel, lines):
                    print(f"{rel}:{line}: a function of {length} lines (limit {MAX_FUNCTION_LINES}): {sig}")
                    bad += 1
    if bad:
        print(f"{bad} shape rule(s) broken")
        return 1
    print("shape: every file under 600 lines, every function outside tests under 100, the top "
          "level as the card draws it, vendor headers only in the bus")
    return 0


def self_test():
    """The checker itself can fail: a tree with one long file and one long function."""
    import tempfile
    with tempfile.TemporaryDirectory() as top:
        os.makedirs(os.path.join(top, "lib", "src"))
        with open(os.path.join(top, "lib", "src", "long_file.h"), "w") as f:
            f.write("// x\n" * (MAX_FILE_LINES + 1))
        with open(os.path.join(top, "lib", "src", "long_function.cc"), "w") as f:
            f.write("int LongFunction(int a) {\n" + "  a += 1;\n" * MAX_FUNCTION_LINES + "  return a;\n}\n\n")
            f.write("int LongSignature(int a,\n                  int b) {\n" + "  a += b;\n" * MAX_FUNCTION_LINES + "  return a;\n}\n")
        with open(os.path.join(top, "lib", "src", "short_test.cc"), "w") as f:
            f.write("void LongTest() {\n" + "  ;\n" * MAX_FUNCTION_LINES + "}\n")
        with open(os.path.join(top, "lib", "src", "vendor.cc"), "w") as f:
            f.write("#include <fastdds/dds/domain/DomainParticipant.hpp>\n")
        os.makedirs(os.path.join(top, "services", "bus", "src"))
        with open(os.path.join(top, "services", "bus", "src", "backend.cc"), "w") as f:
            f.write("#include <dds/dds.h>\n")
        import contextlib, io
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = main(top)
        text = out.getvalue()
        found = (rc == 1 and "long_file.h" in text and "long_function.cc:1:" in text
                 and "long_function.cc:105:" in text and "short_test" not in text
                 and "lib: not an entry of the top level" in text
                 and "services: not an entry" not in text
                 and "lib/src/vendor.cc: includes a vendor" in text and "backend.cc" not in text)
        print(text + ("self-test: passed" if found else "self-test: FAILED"))
        return 0 if found else 1


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(self_test())
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
