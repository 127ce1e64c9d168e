//! The catalogue of candidate mutants: WGSL tokens without comments and white space,
//! and the operators' edits located in the source text (validity is naga's verdict,
//! `shader_files::catalogue`).

use super::mutant::{Mutant, Operator};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Ident,
    Number,
    Punct,
}

#[derive(Clone, Debug)]
struct Token<'a> {
    kind: Kind,
    text: &'a str,
    offset: usize,
}

/// WGSL tokens of `src` without comments and white space.
fn lex(src: &str) -> Vec<Token<'_>> {
    const PUNCT: [&str; 25] = [
        "<<=", ">>=", "->", "<=", ">=", "==", "!=", "&&", "||", "<<", ">>", "+=", "-=", "*=", "/=",
        "%=", "&=", "|=", "^=", "++", "--", "::", "@", "=", "!",
    ];
    let b = src.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if src[i..].starts_with("//") {
            i = src[i..].find('\n').map_or(b.len(), |k| i + k);
        } else if src[i..].starts_with("/*") {
            let mut depth = 0;
            while i < b.len() {
                if src[i..].starts_with("/*") {
                    depth += 1;
                    i += 2;
                } else if src[i..].starts_with("*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Token {
                kind: Kind::Ident,
                text: &src[start..i],
                offset: start,
            });
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            let start = i;
            let hex = src[i..].starts_with("0x") || src[i..].starts_with("0X");
            if hex {
                i += 2;
            }
            while i < b.len() {
                let d = b[i];
                let exp_sign = !hex && (d == b'+' || d == b'-') && matches!(b[i - 1], b'e' | b'E');
                if d.is_ascii_alphanumeric() || d == b'.' || exp_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            out.push(Token {
                kind: Kind::Number,
                text: &src[start..i],
                offset: start,
            });
        } else {
            let len = PUNCT
                .iter()
                .find(|p| src[i..].starts_with(*p))
                .map_or(1, |p| p.len());
            out.push(Token {
                kind: Kind::Punct,
                text: &src[i..i + len],
                offset: i,
            });
            i += len;
        }
    }
    out
}

/// Identifiers after which `<` opens a template list, not a comparison.
const TEMPLATED: [&str; 16] = [
    "vec2",
    "vec3",
    "vec4",
    "mat2x2",
    "mat3x3",
    "mat4x4",
    "array",
    "ptr",
    "atomic",
    "var",
    "texture_1d",
    "texture_2d",
    "texture_3d",
    "bitcast",
    "texture_storage_2d",
    "mat4x3",
];

/// Whether the token before an operator ends an operand (so the operator is binary).
fn ends_operand(t: Option<&Token>) -> bool {
    t.is_some_and(|t| {
        matches!(t.kind, Kind::Ident | Kind::Number) || t.text == ")" || t.text == "]"
    }) && !t.is_some_and(|t| matches!(t.text, "return" | "let" | "var" | "case" | "const"))
}

/// The byte range of each top-level argument of the call whose `(` is token `open`,
/// and the index of the closing `)`.
fn call_arguments(toks: &[Token], src: &str, open: usize) -> Option<(Vec<(usize, usize)>, usize)> {
    let mut depth = 0i32;
    let mut args = Vec::new();
    let mut start = toks.get(open + 1)?.offset;
    for (k, t) in toks.iter().enumerate().skip(open) {
        match t.text {
            "(" | "[" => depth += 1,
            ")" | "]" => {
                depth -= 1;
                if depth == 0 {
                    let end = t.offset;
                    if src[start..end].trim().is_empty() {
                        return Some((args, k));
                    }
                    args.push((start, end));
                    return Some((args, k));
                }
            }
            "," if depth == 1 => {
                args.push((start, t.offset));
                start = toks.get(k + 1)?.offset;
            }
            _ => {}
        }
    }
    None
}

fn trimmed(src: &str, (a, b): (usize, usize)) -> (usize, usize) {
    let s = &src[a..b];
    let lead = s.len() - s.trim_start().len();
    let trail = s.len() - s.trim_end().len();
    (a + lead, b - trail)
}

/// A float literal scaled by `factor`, in WGSL syntax with the literal's suffix.
fn scaled_float(text: &str, factor: f64) -> Option<String> {
    let (digits, suffix) = match text.strip_suffix('f') {
        Some(d) => (d, "f"),
        None => (
            text.strip_suffix('h').unwrap_or(text),
            if text.ends_with('h') { "h" } else { "" },
        ),
    };
    let v: f64 = digits.parse().ok()?;
    if v == 0.0 {
        return None;
    }
    Some(format!("{:e}{suffix}", (v as f32 as f64 * factor) as f32))
}

fn is_float_literal(text: &str) -> bool {
    let hex = text.starts_with("0x") || text.starts_with("0X");
    !hex && (text.contains('.') || text.contains('e') || text.contains('E') || text.ends_with('f'))
}

/// The mutants found so far in one file.
struct Sink<'a> {
    file: &'static str,
    src: &'a str,
    out: Vec<Mutant>,
}

impl Sink<'_> {
    fn push(&mut self, offset: usize, len: usize, replacement: String, operator: Operator) {
        let src = self.src;
        self.out.push(Mutant {
            file: self.file,
            line: src[..offset].matches('\n').count() + 1,
            offset,
            len,
            original: src[offset..offset + len].to_string(),
            replacement,
            operator,
        });
    }
}

/// The catalogue of candidate mutants of one file (validity not yet checked).
pub fn candidates(file: &'static str, src: &str) -> Vec<Mutant> {
    let toks = lex(src);
    let mut sink = Sink {
        file,
        src,
        out: Vec::new(),
    };
    // Template-list depth: `>` closing one is no comparison.
    let mut template_depth = 0usize;
    for (k, t) in toks.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| &toks[j]);
        match (t.kind, t.text) {
            (Kind::Punct, "<") if prev.is_some_and(|p| TEMPLATED.contains(&p.text)) => {
                template_depth += 1;
            }
            (Kind::Punct, ">") if template_depth > 0 => template_depth -= 1,
            (Kind::Punct, ">>") if template_depth > 0 => {
                template_depth = template_depth.saturating_sub(2)
            }
            (Kind::Punct, op @ ("+" | "-" | "*" | "/")) if ends_operand(prev) => {
                let to = match op {
                    "+" => "-",
                    "-" => "+",
                    "*" => "/",
                    _ => "*",
                };
                sink.push(t.offset, 1, to.into(), Operator::ArithmeticSwap);
            }
            (Kind::Punct, op @ ("<" | "<=" | ">" | ">=")) if ends_operand(prev) => {
                let to = match op {
                    "<" => "<=",
                    "<=" => "<",
                    ">" => ">=",
                    _ => ">",
                };
                sink.push(t.offset, op.len(), to.into(), Operator::ComparisonBoundary);
            }
            (Kind::Number, text) if is_float_literal(text) => {
                for factor in [1.0 + 1.0 / 128.0, 1.0 - 1.0 / 128.0] {
                    if let Some(r) = scaled_float(text, factor) {
                        sink.push(t.offset, text.len(), r, Operator::FloatConstant);
                    }
                }
            }
            (Kind::Punct, "[") if ends_operand(prev) => index_mutants(&toks, k, &mut sink),
            (Kind::Ident, name @ ("min" | "max"))
                if toks.get(k + 1).is_some_and(|n| n.text == "(") =>
            {
                let to = if name == "min" { "max" } else { "min" };
                sink.push(t.offset, 3, to.into(), Operator::MinMax);
            }
            (Kind::Ident, name) if toks.get(k + 1).is_some_and(|n| n.text == "(") => {
                call_mutants(&toks, k, name, &mut sink)
            }
            _ => {}
        }
    }
    sink.out
}

/// `a[i]` → `a[(i) + 1]` and `a[(i) - 1]` (the `[` is token `k`).
fn index_mutants(toks: &[Token], k: usize, sink: &mut Sink) {
    let src = sink.src;
    if let Some((args, _close)) = call_arguments(toks, src, k) {
        if let [arg] = args[..] {
            let (a, b) = trimmed(src, arg);
            for shift in ["+ 1", "- 1"] {
                sink.push(
                    a,
                    b - a,
                    format!("({}) {shift}", &src[a..b]),
                    Operator::IndexShift,
                );
            }
        }
    }
}

/// The call `name(…)` at token `k`: operands of `mix`/`select` swapped, `clamp`
/// dropped, neighbouring arguments of other calls swapped.
fn call_mutants(toks: &[Token], k: usize, name: &str, sink: &mut Sink) {
    let src = sink.src;
    let t = &toks[k];
    let Some((args, _)) = call_arguments(toks, src, k + 1) else {
        return;
    };
    let args: Vec<(usize, usize)> = args.iter().map(|&r| trimmed(src, r)).collect();
    let swap = |i: usize, j: usize| -> (usize, usize, String) {
        let (a, b) = (args[i], args[j]);
        (
            a.0,
            b.1 - a.0,
            format!("{}{}{}", &src[b.0..b.1], &src[a.1..b.0], &src[a.0..a.1]),
        )
    };
    match name {
        "mix" | "select" if args.len() == 3 => {
            let (o, l, r) = swap(0, 1);
            sink.push(o, l, r, Operator::SwapOperands);
        }
        "clamp" if args.len() == 3 => {
            let end = toks
                .iter()
                .find(|x| x.offset >= args[2].1 && x.text == ")")
                .map_or(args[2].1, |x| x.offset + 1);
            sink.push(
                t.offset,
                end - t.offset,
                format!("({})", &src[args[0].0..args[0].1]),
                Operator::DropClamp,
            );
        }
        // Commutative built-ins and type constructors: a swap is either
        // equivalent or a different shape, not a plausible slip.
        "dot" | "cross" | "distance" | "vec2" | "vec3" | "vec4" | "array" | "mat2x2" | "mat3x3"
        | "mat4x4" | "fn" | "textureLoad" | "ldexp" | "workgroup_size" | "binding" | "group"
        | "location" | "builtin" | "interpolate" | "atomicAdd" | "atomicLoad" | "atomicStore"
        | "workgroupBarrier" | "storageBarrier" | "arrayLength" | "bitcast" => {}
        _ if args.len() >= 2 => {
            for i in 0..args.len() - 1 {
                let (o, l, r) = swap(i, i + 1);
                sink.push(o, l, r, Operator::SwapArguments);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::super::equivalent::{parse_equivalent, EQUIVALENT_JSON};
    use super::*;

    /// Each entry of the built-in classification names exactly one mutant of the
    /// built-in shaders: none is stale (its line edited away) and none also matches a
    /// mutant it was not written for (it would skip that one's full-corpus stage).
    #[test]
    fn every_built_in_equivalent_names_one_mutant() {
        use crate::gpu::shaders::{built_in_file, FILES};
        let entries = parse_equivalent(EQUIVALENT_JSON).expect("the classification parses");
        let catalogue: Vec<(Mutant, &str)> = FILES
            .iter()
            .flat_map(|&f| {
                let src = built_in_file(f).expect("a built-in shader");
                candidates(f, src).into_iter().map(move |m| (m, src))
            })
            .collect();
        let wrong: Vec<String> = entries
            .iter()
            .filter_map(|e| {
                let lines: Vec<usize> = catalogue
                    .iter()
                    .filter(|(m, src)| e.matches(m, src))
                    .map(|(m, _)| m.line)
                    .collect();
                (lines.len() != 1).then(|| {
                    format!(
                        "{} `{}` -> `{}`: matches the mutants on lines {lines:?}",
                        e.file, e.before, e.after
                    )
                })
            })
            .collect();
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }

    fn ops(src: &str) -> Vec<(Operator, String)> {
        candidates("t.wgsl", src)
            .into_iter()
            .map(|m| (m.operator, m.apply(src)))
            .collect()
    }

    #[test]
    fn binary_operators_not_unary_ones() {
        let m = ops("let a = -b + c * 2.0;");
        assert!(m.contains(&(Operator::ArithmeticSwap, "let a = -b - c * 2.0;".into())));
        assert!(m.contains(&(Operator::ArithmeticSwap, "let a = -b + c / 2.0;".into())));
        assert!(!m.iter().any(|(_, s)| s.starts_with("let a = +b")));
    }

    #[test]
    fn templates_are_not_comparisons() {
        let m = ops("var q: array<vec2<f32>, 4>; let b = x < y;");
        let cmp: Vec<_> = m
            .iter()
            .filter(|(o, _)| *o == Operator::ComparisonBoundary)
            .collect();
        assert_eq!(cmp.len(), 1, "{cmp:?}");
        assert!(cmp[0].1.ends_with("x <= y;"));
    }

    #[test]
    fn constants_scaled_and_zero_skipped() {
        let m = ops("let a = 0.5 + 0.0;");
        let c: Vec<_> = m
            .iter()
            .filter(|(o, _)| *o == Operator::FloatConstant)
            .collect();
        assert_eq!(c.len(), 2);
        assert!(c[0].1.contains("5.0390625e-1"));
    }

    #[test]
    fn calls_swapped_clamp_dropped_comments_skipped() {
        let src =
            "// a + b\nlet m = mix(a, b, t); let c = clamp(x * 2.0, 0.0, 1.0); let f = g(p, q);";
        let m = ops(src);
        assert!(m.iter().any(|(_, s)| s.contains("mix(b, a, t)")));
        assert!(m.iter().any(|(_, s)| s.contains("let c = (x * 2.0);")));
        assert!(m.iter().any(|(_, s)| s.contains("g(q, p)")));
        assert!(!m.iter().any(|(_, s)| s.starts_with("// a - b")));
        let idx = ops("let v = a[i + 1u];");
        assert!(idx.iter().any(|(_, s)| s == "let v = a[(i + 1u) + 1];"));
    }
}
