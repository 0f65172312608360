"""A test-owned LALR grammar for URScript (the part of the language robot programs use).

Blocks close with `end` (indentation is not significant in URScript), statements end at a
newline, `#` starts a comment. Covers def/thread/if/elif/else/while/for-less loops, assignments
(plain, `global`, `local`, indexed), calls with positional and keyword arguments, lists,
poses `p[...]`, strings, numbers, booleans and the usual operators. A malformed call (an
unclosed parenthesis, a missing comma) or a block without `end` does not parse.
"""

from lark import Lark
from lark.exceptions import UnexpectedInput

GRAMMAR = r"""
start: _NL? stmt*

funcdef: "def" NAME "(" params? ")" ":" _NL body "end" _NL
threaddef: "thread" NAME "(" ")" ":" _NL body "end" _NL
params: param ("," param)*
param: NAME ("=" expr)?
body: stmt*

?stmt: simple _NL
     | if_stmt
     | while_stmt
     | funcdef
     | threaddef
simple: expr                         -> expr_stmt
      | postfix "=" expr             -> assign
      | "global" NAME "=" expr       -> global_assign
      | "local" NAME "=" expr        -> local_assign
      | "return" expr?               -> return_stmt
      | "break"                      -> break_stmt
      | "continue"                   -> continue_stmt
      | "halt"                       -> halt_stmt
      | "run" NAME "(" ")"           -> run_thread
      | "join" NAME                  -> join_thread
      | "kill" NAME                  -> kill_thread
if_stmt: "if" expr ":" _NL body elif_part* else_part? "end" _NL
elif_part: "elif" expr ":" _NL body
else_part: "else" ":" _NL body
while_stmt: "while" expr ":" _NL body "end" _NL

?expr: or_expr
?or_expr: and_expr (("or" | "xor") and_expr)*
?and_expr: not_expr ("and" not_expr)*
?not_expr: "not" not_expr -> not_op
         | comparison
?comparison: arith (("==" | "!=" | "<=" | ">=" | "<" | ">") arith)?
?arith: term (("+" | "-") term)*
?term: factor (("*" | "/" | "%") factor)*
?factor: "-" factor -> neg
       | "+" factor -> pos
       | postfix
?postfix: atom
        | postfix "[" expr "]"         -> index
        | postfix "." NAME             -> member
?atom: NUMBER                          -> number
     | STRING                          -> string
     | "True"                          -> true
     | "False"                         -> false
     | NAME                            -> var
     | call
     | "[" [expr ("," expr)*] "]"      -> list
     | POSE_OPEN expr ("," expr)* "]"  -> pose
     | "(" expr ")"
call: NAME "(" [arg ("," arg)*] ")"
?arg: expr
    | NAME "=" expr                    -> kwarg

POSE_OPEN: /p\[/
NAME.0: /(?!p\[)[A-Za-z_][A-Za-z0-9_]*/
NUMBER: /\d+\.\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|\d+([eE][-+]?\d+)?/
STRING: /"[^"\n]*"|'[^'\n]*'/
COMMENT: /#[^\n]*/
_NL: /(\r?\n[ \t]*(#[^\n]*)?)+/
%ignore COMMENT
%ignore /[ \t]+/
"""

_PARSER = None


def parser():
    """The LALR parser (built once)."""
    global _PARSER
    if _PARSER is None:
        _PARSER = Lark(GRAMMAR, parser="lalr", maybe_placeholders=False)
    return _PARSER


class ParseFailure(Exception):
    """A URScript text that does not parse: `line` is 1-based (None when unknown)."""

    def __init__(self, line, message):
        super().__init__(f"line {line}: {message}")
        self.line = line
        self.message = message


def parse(text):
    """Parses URScript text; raises ParseFailure with the line of the first error."""
    if not text.endswith("\n"):
        text += "\n"
    try:
        return parser().parse(text)
    except UnexpectedInput as e:
        line = getattr(e, "line", None)
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ParseFailure(line, first) from None
