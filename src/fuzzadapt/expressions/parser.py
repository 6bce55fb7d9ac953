"""Text -> tree: :func:`parse` checks an expression's length and bracket depth, parses it with
:func:`ast.parse` (``mode="eval"``, which runs nothing), checks the tree's depth and translates it
into the tree of :mod:`.grammar`, refusing every construct outside the grammar with a
:class:`~fuzzadapt.errors.ConfigError` that names the key, quotes the text and names the token."""

import ast
import difflib
import math
import re

from ..errors import ConfigError
from .grammar import FUNCTIONS, CONSTANTS, MAX_LENGTH, MAX_BRACKET_DEPTH, MAX_DEPTH, Num, Name, Unary, Binary, Call

__all__ = ["parse", "names_in", "quote"]

_UNARY = {ast.UAdd: "+", ast.USub: "-"}
_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_REJECTED_BINARY = {
    ast.FloorDiv: "`//`", ast.Mod: "`%`", ast.MatMult: "`@`", ast.BitXor: "`^` (write powers as `**`)",
    ast.BitAnd: "`&`", ast.BitOr: "`|`", ast.LShift: "`<<`", ast.RShift: "`>>`",
}
_REJECTED_UNARY = {ast.Not: "`not`", ast.Invert: "`~`"}
_COMPARE = {ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=",
            ast.Is: "is", ast.IsNot: "is not", ast.In: "in", ast.NotIn: "not in"}
_CONSTRUCTS = {
    ast.Lambda: "a lambda",
    ast.ListComp: "a comprehension", ast.SetComp: "a comprehension", ast.DictComp: "a comprehension",
    ast.GeneratorExp: "a comprehension",
    ast.IfExp: "a conditional expression (`... if ... else ...`)",
    ast.List: "a list", ast.Tuple: "a tuple", ast.Set: "a set", ast.Dict: "a dict",
    ast.JoinedStr: "an f-string", ast.FormattedValue: "an f-string",
    ast.NamedExpr: "an assignment (`:=`)", ast.Starred: "`*` unpacking", ast.Slice: "a slice",
    ast.Await: "`await`", ast.Yield: "`yield`", ast.YieldFrom: "`yield`",
}


def quote(text, limit=80):
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _Parser:
    """Translates one :mod:`ast` tree into the whitelisted tree, or raises naming the token."""

    def __init__(self, text, key, names, functions, constants, explain):
        self.text, self.key = text, key
        self.names, self.functions, self.constants = names, functions, constants
        self.explain = explain or {}

    def fail(self, problem):
        raise ConfigError(f"{self.key}: `{quote(self.text)}`: {problem}")

    def segment(self, node):
        seg = ast.get_source_segment(self.text, node)
        return quote(seg if seg is not None else type(node).__name__, 60)

    def name(self, node):
        ident = node.id
        if ident.startswith("_"):
            self.fail(f"names starting with `_` are not allowed: `{quote(ident, 40)}`")
        if ident in self.names or ident in self.constants:
            return Name(ident)
        if ident in self.functions:
            self.fail(f"`{ident}` is a function: call it as `{ident}(...)`")
        if ident in self.explain:
            self.fail(f"name `{ident}` is not allowed here: {self.explain[ident]}")
        known = sorted(set(self.names) | set(self.constants))
        close = difflib.get_close_matches(ident, known, n=1)
        hint = f" (did you mean `{close[0]}`?)" if close else ""
        listing = ", ".join(known[:40]) + (", ..." if len(known) > 40 else "")
        self.fail(f"unknown name `{quote(ident, 40)}`{hint}; allowed: {listing}")

    def call(self, node):
        if not isinstance(node.func, ast.Name):
            self.fail(f"only the named functions can be called, not `{self.segment(node.func)}`")
        func = node.func.id
        if func.startswith("_"):
            self.fail(f"names starting with `_` are not allowed: `{quote(func, 40)}`")
        if func not in self.functions:
            if func in self.names or func in self.constants:
                self.fail(f"`{func}` is not a function")
            self.fail(f"function `{quote(func, 40)}` is not allowed; allowed: {', '.join(self.functions)}")
        if node.keywords:
            kw = node.keywords[0]
            shown = f"**{self.segment(kw.value)}" if kw.arg is None else f"{kw.arg}=..."
            self.fail(f"keyword arguments are not allowed in `{func}(...)`: `{shown}`")
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                self.fail(f"`*` unpacking is not allowed in `{func}(...)`: `{self.segment(arg)}`")
        _, lo, hi = self.functions[func]
        n = len(node.args)
        if n < lo or (hi is not None and n > hi):
            want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo} to {hi}")
            self.fail(f"function `{func}` takes {want} argument{'s' if want != '1' else ''}, got {n}")
        return Call(func, tuple(self.convert(a) for a in node.args))

    def convert(self, node):
        kind = type(node)
        if kind is ast.Expression:
            return self.convert(node.body)
        if kind is ast.Constant:
            value = node.value
            if type(value) in (int, float):
                try:
                    number = float(value)
                except OverflowError:
                    self.fail(f"number `{self.segment(node)}` is too large")
                if not math.isfinite(number):
                    self.fail(f"number `{self.segment(node)}` is not finite")
                return Num(number)
            if isinstance(value, (str, bytes)):
                self.fail(f"strings are not allowed: `{self.segment(node)}`")
            if isinstance(value, complex):
                self.fail(f"complex numbers are not allowed: `{self.segment(node)}`")
            self.fail(f"`{self.segment(node)}` is not allowed (only int and float numbers)")
        if kind is ast.Name:
            return self.name(node)
        if kind is ast.UnaryOp:
            op = type(node.op)
            if op in _REJECTED_UNARY:
                self.fail(f"operator {_REJECTED_UNARY[op]} is not allowed")
            return Unary(_UNARY[op], self.convert(node.operand))
        if kind is ast.BinOp:
            op = type(node.op)
            if op in _REJECTED_BINARY:
                self.fail(f"operator {_REJECTED_BINARY[op]} is not allowed")
            return Binary(_BINARY[op], self.convert(node.left), self.convert(node.right))
        if kind is ast.Call:
            return self.call(node)
        if kind is ast.Attribute:
            self.fail(f"attribute access `.{quote(node.attr, 40)}` is not allowed")
        if kind is ast.Subscript:
            self.fail(f"subscripts are not allowed: `{self.segment(node)}`")
        if kind is ast.BoolOp:
            self.fail(f"`{'and' if isinstance(node.op, ast.And) else 'or'}` is not allowed")
        if kind is ast.Compare:
            self.fail(f"comparisons are not allowed: `{_COMPARE.get(type(node.ops[0]), '?')}`")
        if kind in _CONSTRUCTS:
            self.fail(f"{_CONSTRUCTS[kind]} is not allowed: `{self.segment(node)}`")
        self.fail(f"`{type(node).__name__}` is not allowed: `{self.segment(node)}`")


_BRACKETS_OPEN = "([{"
_BRACKETS_CLOSE = ")]}"


def _bracket_depth(text):
    depth = deepest = 0
    for ch in text:
        if ch in _BRACKETS_OPEN:
            depth += 1
            deepest = max(deepest, depth)
        elif ch in _BRACKETS_CLOSE:
            depth -= 1
    return deepest


def _tree_depth(root):
    """Depth of an :mod:`ast` tree, iteratively (no recursion on hostile input)."""
    deepest, stack = 0, [(root, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_DEPTH:
            return depth
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
    return deepest


def parse(text, *, key, names=(), functions=None, explain=None):
    """The whitelisted tree of one expression.

    Parameters
    ----------
    text : str or int or float
        The expression (a number is taken as a constant).
    key : str
        Where it comes from (``"plant.F[0]"``), the start of every error message.
    names : iterable of str
        The variable names it may use (besides the :data:`CONSTANTS`, i.e. ``pi``).
    functions : mapping, optional
        The functions it may call (default :data:`FUNCTIONS`; a sub-mapping restricts them).
    explain : mapping of str to str, optional
        Names that exist but may not be used here, with the reason (e.g. a current state in H),
        given in the error instead of "unknown name".

    Raises
    ------
    ConfigError
        Naming ``key``, quoting the expression and naming the offending token.
    """
    functions = FUNCTIONS if functions is None else functions
    if type(text) in (int, float):
        if not math.isfinite(text):
            raise ConfigError(f"{key}: the number {text} is not finite")
        return Num(float(text))
    if not isinstance(text, str):
        raise ConfigError(f"{key}: must be an expression (a string) or a number, got {type(text).__name__} "
                          f"`{quote(repr(text), 60)}`")
    if len(text) > MAX_LENGTH:
        raise ConfigError(f"{key}: `{quote(text)}`: the expression is {len(text)} characters long; the limit is "
                          f"{MAX_LENGTH}")
    bad = re.search(r"[^\x20-\x7e\t\n\r]", text)
    if bad:
        raise ConfigError(f"{key}: `{quote(text.encode('unicode_escape').decode())}`: character "
                          f"{bad.group()!a} at position {bad.start() + 1} is not allowed (printable ASCII only)")
    if not text.strip():
        raise ConfigError(f"{key}: the expression is empty")
    if _bracket_depth(text) > MAX_BRACKET_DEPTH:
        raise ConfigError(f"{key}: `{quote(text)}`: brackets nest more than {MAX_BRACKET_DEPTH} deep")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        where = f" at column {exc.offset}" if exc.offset else ""
        raise ConfigError(f"{key}: `{quote(text)}`: not a valid expression ({exc.msg}{where})") from None
    except (ValueError, RecursionError, MemoryError) as exc:
        raise ConfigError(f"{key}: `{quote(text)}`: cannot be parsed ({type(exc).__name__})") from None
    if _tree_depth(tree) > MAX_DEPTH:
        raise ConfigError(f"{key}: `{quote(text)}`: the expression nests more than {MAX_DEPTH} deep")
    return _Parser(text.strip(), key, frozenset(names), functions, CONSTANTS, explain).convert(tree)


def names_in(node):
    """The variable and constant names a tree uses, as a frozenset."""
    found, stack = set(), [node]
    while stack:
        item = stack.pop()
        if isinstance(item, Name):
            found.add(item.id)
        elif isinstance(item, Unary):
            stack.append(item.operand)
        elif isinstance(item, Binary):
            stack.extend((item.left, item.right))
        elif isinstance(item, Call):
            stack.extend(item.args)
    return frozenset(found)
