"""The naostack IDL parser for idlgen.py: module, const, @final, struct, members of base types,
bounded string<N>, sequence<T, N>, fixed arrays [N] (N a number or a const)."""
import re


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
