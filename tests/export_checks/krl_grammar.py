"""Test-owned LALR grammars for KUKA KRL: a `.src` program and its `.dat` data list.

Keywords are case-insensitive (as in KRL), `;` starts a comment (folds are comments), lines
end with LF or CRLF, `&...` header lines come before `DEF`/`DEFDAT`. The `.src` grammar has
motion statements (PTP/LIN/CIRC and their _REL forms with C_PTP/C_DIS/C_VEL/C_ORI),
assignments, calls, interrupts, IF/WHILE/LOOP/FOR/REPEAT, WAIT, declarations *without*
initialisation (initialisation in a declaration is only legal in a data list), and
expressions with aggregates `{A1 0.0,A2 -90.0}`. An unknown approximation (`C_PTPX`), a
missing comma in an aggregate, or a missing `END`/`ENDDAT` does not parse.
"""

from lark import Lark
from lark.exceptions import UnexpectedInput

COMMON = r"""
?expr: or_expr
?or_expr: and_expr ((_OR | _EXOR) and_expr)*
?and_expr: not_expr (_AND not_expr)*
?not_expr: _NOT not_expr -> not_op
         | comparison
?comparison: arith (("==" | "<>" | "<=" | ">=" | "<" | ">") arith)?
?arith: term (("+" | "-") term)*
?term: factor (("*" | "/") factor)*
?factor: "-" factor -> neg
       | "+" factor -> pos
       | postfix
?postfix: atom
        | postfix "[" [expr ("," expr)*] "]"   -> index
        | postfix "." NAME                     -> member
?atom: NUMBER                                  -> number
     | STRING                                  -> string
     | _TRUE                                   -> true
     | _FALSE                                  -> false
     | ENUM_VALUE                              -> enum
     | NAME                                    -> var
     | call
     | aggregate
     | "(" expr ")"
call: NAME "(" [expr ("," expr)*] ")"
aggregate: "{" (NAME ":")? [member_init ("," member_init)*] "}"
member_init: NAME expr

_AND.2: /AND\b/i
_OR.2: /OR\b/i
_EXOR.2: /EXOR\b/i
_NOT.2: /NOT\b/i
_TRUE.2: /TRUE\b/i
_FALSE.2: /FALSE\b/i
ENUM_VALUE: /#[A-Za-z_][A-Za-z0-9_]*/
NAME: /[A-Za-z_$][A-Za-z0-9_$]*/
NUMBER: /\d+\.\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|\d+([eE][-+]?\d+)?|'[BH][0-9A-F]+'/
STRING: /"[^"\r\n]*"/
HEADER: /&[^\r\n]*/
COMMENT: /;[^\r\n]*/
_NL: /((\r?\n)[ \t]*(;[^\r\n]*)?)+/
%ignore COMMENT
%ignore /[ \t]+/
"""

SRC_GRAMMAR = r"""
start: _NL? (HEADER _NL)* routine+
routine: _GLOBAL? _DEF NAME "(" [param ("," param)*] ")" _NL body _END _NL?
       | _GLOBAL? _DEFFCT NAME NAME "(" [param ("," param)*] ")" _NL body _ENDFCT _NL?
param: NAME (":" (_IN | _OUT))?
body: stmt*

?stmt: simple _NL
     | if_stmt | while_stmt | loop_stmt | for_stmt | repeat_stmt
simple: postfix "=" expr                                -> assign
      | call                                            -> call_stmt
      | motion
      | _GLOBAL? _INTERRUPT _DECL NUMBER _WHEN expr _DO call -> interrupt_decl
      | _INTERRUPT (_ON | _OFF | _ENABLE | _DISABLE) NUMBER? -> interrupt_switch
      | _WAIT _SEC expr                                 -> wait_sec
      | _WAIT _FOR expr                                 -> wait_for
      | _HALT                                           -> halt
      | _RETURN expr?                                   -> return_stmt
      | _EXIT                                           -> exit_stmt
      | _CONTINUE                                       -> continue_stmt
      | _BRAKE                                          -> brake
      | _DECL _GLOBAL? NAME NAME dims? ("," NAME dims?)* -> decl
      | SIMPLE_TYPE NAME dims? ("," NAME dims?)*        -> typed_decl
      | _EXT NAME "(" [ext_param ("," ext_param)*] ")"   -> ext
dims: "[" [NUMBER ("," NUMBER)*] "]"
ext_param: NAME (":" (_IN | _OUT))?
motion: MOTION expr APPROX?
      | CIRC expr "," expr APPROX?
if_stmt: _IF expr _THEN _NL body (_ELSE _NL body)? _ENDIF _NL
while_stmt: _WHILE expr _NL body _ENDWHILE _NL
loop_stmt: _LOOP _NL body _ENDLOOP _NL
for_stmt: _FOR NAME "=" expr _TO expr (_STEP expr)? _NL body _ENDFOR _NL
repeat_stmt: _REPEAT _NL body _UNTIL expr _NL

MOTION.2: /(PTP_REL|LIN_REL|PTP|LIN)\b/i
CIRC.2: /(CIRC_REL|CIRC)\b/i
APPROX.2: /(C_PTP|C_DIS|C_VEL|C_ORI)\b/i
SIMPLE_TYPE.2: /(INT|REAL|BOOL|CHAR)\b/i
_GLOBAL.2: /GLOBAL\b/i
_DEF.2: /DEF\b/i
_DEFFCT.2: /DEFFCT\b/i
_END.2: /END\b/i
_ENDFCT.2: /ENDFCT\b/i
_IN.2: /IN\b/i
_OUT.2: /OUT\b/i
_INTERRUPT.2: /INTERRUPT\b/i
_DECL.2: /DECL\b/i
_WHEN.2: /WHEN\b/i
_DO.2: /DO\b/i
_ON.2: /ON\b/i
_OFF.2: /OFF\b/i
_ENABLE.2: /ENABLE\b/i
_DISABLE.2: /DISABLE\b/i
_WAIT.2: /WAIT\b/i
_SEC.2: /SEC\b/i
_FOR.2: /FOR\b/i
_HALT.2: /HALT\b/i
_RETURN.2: /RETURN\b/i
_EXIT.2: /EXIT\b/i
_CONTINUE.2: /CONTINUE\b/i
_BRAKE.2: /BRAKE\b/i
_EXT.2: /EXT\b/i
_IF.2: /IF\b/i
_THEN.2: /THEN\b/i
_ELSE.2: /ELSE\b/i
_ENDIF.2: /ENDIF\b/i
_WHILE.2: /WHILE\b/i
_ENDWHILE.2: /ENDWHILE\b/i
_LOOP.2: /LOOP\b/i
_ENDLOOP.2: /ENDLOOP\b/i
_TO.2: /TO\b/i
_STEP.2: /STEP\b/i
_ENDFOR.2: /ENDFOR\b/i
_REPEAT.2: /REPEAT\b/i
_UNTIL.2: /UNTIL\b/i
""" + COMMON

DAT_GRAMMAR = r"""
start: _NL? (HEADER _NL)* _DEFDAT NAME _PUBLIC? _NL entry* _ENDDAT _NL?
?entry: decl _NL
      | _EXT NAME "(" [NAME ("," NAME)*] ")" _NL     -> ext
decl: _DECL _GLOBAL? _CONST? NAME NAME dims? ("=" expr)?
dims: "[" [NUMBER ("," NUMBER)*] "]"

_DEFDAT.2: /DEFDAT\b/i
_ENDDAT.2: /ENDDAT\b/i
_PUBLIC.2: /PUBLIC\b/i
_DECL.2: /DECL\b/i
_GLOBAL.2: /GLOBAL\b/i
_CONST.2: /CONST\b/i
_EXT.2: /EXT\b/i
""" + COMMON

_PARSERS = {}


class ParseFailure(Exception):
    """A KRL text that does not parse: `line` is 1-based (None when unknown)."""

    def __init__(self, line, message):
        super().__init__(f"line {line}: {message}")
        self.line = line
        self.message = message


def parser(kind):
    """The LALR parser for "src" or "dat" (built once each)."""
    if kind not in _PARSERS:
        grammar = {"src": SRC_GRAMMAR, "dat": DAT_GRAMMAR}[kind]
        _PARSERS[kind] = Lark(grammar, parser="lalr", maybe_placeholders=False)
    return _PARSERS[kind]


def parse(text, kind):
    """Parses a .src ("src") or .dat ("dat") text; raises ParseFailure at the first error."""
    if not text.endswith("\n"):
        text += "\n"
    try:
        return parser(kind).parse(text)
    except UnexpectedInput as e:
        line = getattr(e, "line", None)
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ParseFailure(line, first) from None
