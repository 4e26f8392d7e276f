"""A block's native C: its kernels, prepare and rules translated, and the tables the FMI layer reads.

    source = block_source(SPECS["Clutch"], guid)     # one C99 file; with runtime/ it is the FMU's sources/

What is translated (components.fmi.c.translate), so that no equation is written twice: the
kernel's prepare, initial, start, evaluate and update, and each cross-check's condition
(ports.rule).  What is written from the declarations (BlockSpec): the parameter record, the range
checks and their messages (Var.allowed, the words of ports.ParameterError and CrossCheckError),
the variable table in value-reference order, the flanges a doStep carries and whether a node
evaluates eagerly (as components/fmi/slave.py decides).  The FMI layer itself is
runtime/bk_fmi2.c, the same for every block.

A block whose prepare or rules leave the subset (strings, classes, rules that are functions) is
not native yet: NotNative says which part and why.
"""
from __future__ import annotations

from ...errors import BadInput
from ...kernel import keep_update
from ...ports import INPUT, OUTPUT, PARAMETER
from .ctypes_of import FLOAT, INT, STR, TEXT, Params, Scalar, Tup, field, unify
from .translate import Translator, TypeClash, Unsupported, cstr

PARAM_TYPES = {"Real": FLOAT, "Integer": INT, "String": STR}
KIND = {PARAMETER: "BK_PARAMETER", INPUT: "BK_INPUT", OUTPUT: "BK_OUTPUT"}
TYPE = {"Real": "BK_REAL", "Integer": "BK_INTEGER", "Boolean": "BK_BOOLEAN", "String": "BK_STRING"}


class NotNative(BadInput):
    """A block whose prepare or rules the translator cannot take yet."""


def cnum(v: float) -> str:
    r = repr(float(v))
    return {"inf": "INFINITY", "-inf": "(-INFINITY)", "nan": "NAN"}.get(r, r)


def params_type(spec, cname="bk_params") -> Params:
    fields = []
    for v in spec.parameters:
        if v.type not in PARAM_TYPES:
            raise NotNative(f"{spec.name}: parameter {v.name} is a {v.type}; the native build takes Real and "
                            f"Integer parameters only so far")
        fields.append((v.name, PARAM_TYPES[v.type]))
    return Params(tuple(fields), cname)


def rule_condition(check):
    """The `holds` function of a ports.rule cross-check, or None for a cross-check that is a
    function of its own (None or (names, text))."""
    cells = dict(zip(check.__code__.co_freevars, (c.cell_contents for c in check.__closure__ or ())))
    if getattr(check, "__qualname__", "").startswith("rule.") and "holds" in cells:
        return cells["holds"]
    return None


def translate_rules(unit: Translator, spec, PP):
    """[(ports.rule, its condition's C) or (None, a check function's C)], in the spec's order."""
    rules = []
    decls = {v.name: v for v in spec.parameters}
    for check in spec.cross_checks:
        holds = rule_condition(check)
        if holds is not None:
            rules.append((check, unit.function(holds, (PP,))))
        else:
            rules.append((None, unit.function(check, (PP,), check=(spec.name, decls))))
    return rules


def check_lines(spec, rules) -> list:
    """The body of a block's parameter check: ranges, then cross-checks, as BlockSpec.checked runs them."""
    lines = []
    for v in spec.parameters:
        if v.type != "String":  # any text is a string (its rules are the cross-checks')
            lines += range_check(spec, v)
    for check, fn in rules:
        if check is None:
            lines.append(f"    if ({fn.cname}(p, why)) return 1; /* {fn.cname[2:]} */")
        else:
            lines += cross_check(spec, check, fn)
    return lines


def kernel_types(unit: Translator, spec, P):
    """The memory's type S, unified over initial, start and update until it settles (an int slot
    that update makes a float is a float), and the kernel functions for it."""
    k = spec.kernel
    U = Tup((FLOAT,) * len(spec.inputs))
    initial = unit.function(k.initial, (P,))
    S = initial.ret
    for _ in range(10):
        start = unit.function(k.start, (P, S, FLOAT, U))
        evaluate = unit.function(k.evaluate, (P, S, FLOAT, U))
        if not (isinstance(evaluate.ret, Tup) and len(evaluate.ret.items) == 2):
            raise NotNative(f"{spec.name}: evaluate returns {evaluate.ret!r}, not (y, z)")
        Y, Z = evaluate.ret.items
        update = unit.function(k.update, (P, S, FLOAT, FLOAT, U, Y, Z))
        new = unify(unify(S, start.ret), update.ret)
        if new == S:
            return S, U, Y, Z, initial, start, evaluate, update
        S = new
    raise NotNative(f"{spec.name}: the memory's type does not settle")


def range_check(spec, v) -> list:
    """C that refuses a value outside the range, with ports.ParameterError's words."""
    head = f"{spec.name}: parameter {v.name} = "
    val = f"p->{v.name}"
    lines = [f"    /* {v.name}: {v.allowed()} */"]

    def refuse(cond, allowed):
        show = f'bk_printf(why, "%lld", (long long){val})' if v.type == "Integer" else f"bk_repr(why, {val})"
        lines.append(f"    if ({cond}) {{ bk_printf(why, \"%s\", {cstr(head)}); {show}; "
                     f"bk_printf(why, \"%s\", {cstr(' is out of range; allowed: ' + allowed)}); return 1; }}")

    x = f"((double){val})"
    if v.type == "Real":
        refuse(f"!isfinite({x})", "a finite number in " + v.allowed())
    conds = []
    if v.min is not None:
        conds.append(f"{x} < {cnum(v.min)}" + (f" || {x} == {cnum(v.min)}" if v.exclusive_min else ""))
    if v.max is not None:
        conds.append(f"{x} > {cnum(v.max)}" + (f" || {x} == {cnum(v.max)}" if v.exclusive_max else ""))
    if conds:
        refuse(" || ".join(f"({c})" for c in conds), v.allowed())
    return lines


def cross_check(spec, check, fn) -> list:
    names, text = check.names, check.text
    decls = {v.name: v for v in spec.parameters}

    def show(n):
        if decls[n].type == "String":
            return f'bk_printf(why, "%s", bk_cat_str_repr(bk_none(), p->{n}.s).s)'
        return (f'bk_printf(why, "%lld", (long long)p->{n})' if decls[n].type == "Integer"
                else f"bk_repr(why, p->{n})")

    body = [f'bk_printf(why, "%s", {cstr(f"{spec.name}: parameter {names[0]} = ")})', show(names[0]),
            f'bk_printf(why, "%s", {cstr(" is out of range")})']
    for i, n in enumerate(names[1:]):
        body += [f'bk_printf(why, "%s", {cstr((" given " if i == 0 else ", ") + n + " = ")})', show(n)]
    body.append(f'bk_printf(why, "%s", {cstr("; allowed: " + text)})')
    ok = f"{fn.cname}(p)"
    truth = ok if fn.ret == Scalar("bool", 0, "int") else f"(({ok}) != 0)"
    return [f"    /* rule: {text[:70]} */", f"    if (!{truth}) {{ " + "; ".join(body) + "; return 1; }"]


def block_source(spec, guid: str) -> str:
    """The C99 file of one block's native FMU (with runtime/ beside it, all its sources)."""
    k = spec.kernel
    unit = Translator()
    PP = params_type(spec)
    try:
        prepare = unit.function(k.prepare, (PP,))
        P = prepare.ret
        S, U, Y, Z, initial, start, evaluate, update = kernel_types(unit, spec, P)
        rules = translate_rules(unit, spec, PP)
        explain = unit.function(k.explain, (P, S, FLOAT, U)) if k.explain is not None else None
    except (Unsupported, TypeClash) as e:
        raise NotNative(f"{spec.name}: {e}") from None
    c = unit.c
    outs, ins, pars = spec.outputs, spec.inputs, spec.parameters
    if len(Y.items) != len(outs):
        raise NotNative(f"{spec.name}: evaluate gives {len(Y.items)} outputs, the spec declares {len(outs)}")
    # the C type of every tuple, named before the kernels that use them
    for t in (P, S, U, Y, Z, Tup((Y, Z))):
        c(t)
    kernels = unit.source([prepare, initial, start, evaluate, update] + [fn for _, fn in rules]
                          + ([explain] if explain else []))
    real_out = [v for v in outs if v.type == "Real"]
    eager = bool(real_out) and (spec.node is not None or all(v.depends == () for v in real_out))
    flanges = spec.flanges
    events = [outs.index(v) for v in outs if v.event]
    lines = [
        f"/* {spec.name}: {spec.description}.",
        " * Generated by components/fmi/c/block.py from the block's Python kernels (components/); do not edit.",
        " * Build: cc -std=c99 -O2 -shared -fPIC -I. " + f"{spec.name}.c -o {spec.name}.so -lm  (sources/buildDescription.xml) */",
        "#pragma STDC FP_CONTRACT OFF /* no fused multiply-add: each operation rounds as the Python kernel's */",
        f"#define BK_BLOCK {cstr(spec.name)}",
        f"#define BK_GUID {cstr(guid)}",
        '#include "bk_glibc.h"',
        '#include "bk_python.h"',
        '#include "bk_support.h"',
        '#include "bk_prepare.h"',
        "",
        "typedef struct {",
        *[f"    {PARAM_TYPES[v.type].c} {v.name};" for v in pars],
        "} bk_params;",
        "",
        kernels,
        f"typedef struct {{ {c(P)} P; {c(S)} S; {c(Y)} y; {c(Z)} z; }} bk_model;",
        "",
        f"#define BK_N_VARS {len(spec.variables)}",
        f"#define BK_N_INPUTS {len(ins)}",
        f"#define BK_N_OUTPUTS {len(outs)}",
        f"#define BK_N_FLANGES {len(flanges)}",
        f"#define BK_EAGER {int(eager)}",
        f"#define BK_N_EVENTS {len(events)} /* outputs whose changes are events (ports.Var.event) */",
        "static const int BK_EVENTS[" + str(max(1, len(events))) + "] = {" + (", ".join(map(str, events)) or "0")
        + "};",
        "static const int BK_FLANGES[" + str(max(1, len(flanges))) + "][2] = {"
        + (", ".join(f"{{{i}, {j}}}" for i, j in flanges) or "{0, 0}") + "};",
        "static const bk_var BK_VARS[BK_N_VARS] = {",
    ]
    in_names, out_names = [v.name for v in ins], [v.name for v in outs]
    for v in spec.variables:  # value reference = place in spec.variables (as PythonFMU numbers them)
        if v.kind == PARAMETER:
            index = f"offsetof(bk_params, {v.name})"
        elif v.kind == INPUT:
            index = str(in_names.index(v.name))
        else:
            index = str(out_names.index(v.name))
        start_value = cnum(v.start) if (v.kind != OUTPUT and v.type in ("Real", "Integer") and v.start is not None) else "0.0"
        if v.type == "String":
            index = f"offsetof(bk_params, {v.name})"
        lines.append(f"    {{{cstr(v.name)}, {KIND[v.kind]}, {TYPE[v.type]}, {index}, {start_value}, {cstr(v.unit)}}},")
    lines += ["};", "", "static void bk_defaults(bk_params *p)", "{"]
    for v in pars:
        if v.type == "String":
            lines.append(f"    p->{v.name}.s = {cstr(v.start or '')};")
        else:
            lines.append(f"    p->{v.name} = {cnum(v.start) if v.type == 'Real' else f'INT64_C({int(v.start)})'};")
    lines += ["}", "",
              "/* the parameters' ranges (BlockSpec) and cross-checks (ports.rule), in the order BlockSpec.checked "
              "runs them */",
              "static int bk_check(const bk_params *p, bk_text *why)", "{"]
    lines += check_lines(spec, rules)
    lines += ["    return 0;", "}", ""]
    u_fill = " ".join(f"U.v[{i}] = u[{i}];" for i in range(len(ins)))
    conv = unit.convert
    lines += [
        f"static {c(U)} bk_u(const double *u) {{ {c(U)} U; {u_fill} return U; }}",
        "",
        "static void bk_prepare(bk_model *m, const bk_params *p)",
        "{",
        f"    m->P = {prepare.cname}(p);",
        f"    m->S = {conv(f'{initial.cname}(m->P)', initial.ret, S)};",
        "}",
        "",
        "static void bk_start(bk_model *m, double t, const double *u)",
        "{",
        f"    m->S = {conv(f'{start.cname}(m->P, m->S, t, bk_u(u))', start.ret, S)};",
        "}",
        "",
        "static void bk_evaluate(bk_model *m, double t, const double *u, double *y)",
        "{",
        f"    {c(evaluate.ret)} r = {evaluate.cname}(m->P, m->S, t, bk_u(u));",
        "    m->y = r.f0;",
        "    m->z = r.f1;",
        *[f"    y[{i}] = (double)m->y{field(Y, i)};" for i in range(len(outs))],
        "}",
        "",
        "static void bk_update(bk_model *m, double t, double h, const double *u)",
        "{",
        ("    (void)t; (void)h; (void)u; (void)m; /* keep_update: nothing to commit */" if k.update is keep_update else
         f"    m->S = {conv(f'{update.cname}(m->P, m->S, t, h, bk_u(u), m->y, m->z)', update.ret, S)};"),
        "}",
        "",
        "static int bk_explain(const bk_model *m, double t, const double *u, bk_text *why)",
        "{",
        *([f"    bk_msg r = {conv(f'{explain.cname}(m->P, m->S, t, bk_u(u))', explain.ret, TEXT)};",
           '    if (r.some) bk_printf(why, "%s", r.s);',
           "    return r.some; /* the kernel's explain(): why the outputs are not finite */"] if explain else
          ["    (void)m; (void)t; (void)u; (void)why;",
           "    return 0; /* the block has no explain(): the message lists the inputs */"]),
        "}",
        "",
        '#include "bk_fmi2.c"',
        "",
    ]
    # the converters the glue asked for after the kernels were written
    text = "\n".join(lines)
    extra = [x for x in unit.converter_lines if x not in kernels]
    if extra:
        text = text.replace(f"typedef struct {{ {c(P)} P;", "\n".join(extra) + f"\n\ntypedef struct {{ {c(P)} P;", 1)
    return text
