//! One mutant of a WGSL file: the operator that made it and the bytes it replaces (leaf).

use serde::Serialize;

/// One mutation operator (the names are cargo-mutants' and the literature's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operator {
    /// `+` ↔ `-`, `*` ↔ `/` (binary).
    ArithmeticSwap,
    /// A float constant × (1 ± 2⁻⁷).
    FloatConstant,
    /// `<` ↔ `<=`, `>` ↔ `>=`.
    ComparisonBoundary,
    /// An index `a[i]` → `a[i ± 1]`.
    IndexShift,
    /// `mix(a, b, t)` → `mix(b, a, t)`, `select(f, t, c)` → `select(t, f, c)`.
    SwapOperands,
    /// `min` ↔ `max`.
    MinMax,
    /// `clamp(x, lo, hi)` → `x`.
    DropClamp,
    /// Two neighbouring arguments of a call swapped (validates only when they have one type).
    SwapArguments,
}

/// One mutant: replace `len` bytes at `offset` of `file` by `replacement`.
#[derive(Clone, Debug, Serialize)]
pub struct Mutant {
    pub file: &'static str,
    pub line: usize,
    pub offset: usize,
    pub len: usize,
    pub original: String,
    pub replacement: String,
    pub operator: Operator,
}

impl Mutant {
    /// The mutated file text.
    pub fn apply(&self, source: &str) -> String {
        format!(
            "{}{}{}",
            &source[..self.offset],
            self.replacement,
            &source[self.offset + self.len..]
        )
    }

    /// The mutated line before and after the edit, trimmed: what an [`Equivalent`]
    /// entry names, so that it survives edits elsewhere in the file.
    pub fn line_change(&self, source: &str) -> (String, String) {
        let start = source[..self.offset].rfind('\n').map_or(0, |i| i + 1);
        let end = source[self.offset..]
            .find('\n')
            .map_or(source.len(), |i| self.offset + i);
        let mutated = self.apply(source);
        let m_end = mutated[start..]
            .find('\n')
            .map_or(mutated.len(), |i| start + i);
        (
            source[start..end].trim().to_string(),
            mutated[start..m_end].trim().to_string(),
        )
    }

    /// A one-line diff: `file:line: -old +new` with the line's text.
    pub fn diff(&self, source: &str) -> String {
        let (before, after) = self.line_change(source);
        format!("{}:{}:\n- {before}\n+ {after}", self.file, self.line)
    }
}
