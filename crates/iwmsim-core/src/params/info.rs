//! What a parameter's metadata says: its allowed values ([`Allowed`]) and the record of one
//! parameter ([`ParamInfo`]), with the checks and errors they give.

use crate::error::{Error, Result, readable, readable_text};

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Allowed {
    /// A finite number in `[lo, hi]`.
    Range(f64, f64),
    /// A finite number > 0.
    Positive,
    /// A whole number in `[lo, hi]`.
    Integer(u64, u64),
    /// A finite number whose bounds depend on other fields; the text states the rule (the
    /// check is written beside the model's validation).
    Rule(&'static str),
    /// One of these names.
    Choice(&'static [&'static str]),
    /// `true` or `false`.
    Flag,
    /// Free text.
    Text,
    /// A list or table of numbers; the text states its shape.
    Numbers(&'static str),
}

impl Allowed {
    /// The allowed values in words, with `unit` after numeric bounds.
    pub fn describe(&self, unit: &str) -> String {
        let u = if unit.is_empty() || unit == "-" { String::new() } else { format!(" {unit}") };
        match *self {
            Allowed::Range(lo, hi) => match (lo.is_finite(), hi.is_finite()) {
                (true, true) => format!("a finite number in [{lo}, {hi}]{u}"),
                (true, false) => format!("a finite number >= {lo}{u}"),
                (false, true) => format!("a finite number <= {hi}{u}"),
                (false, false) => "a finite number".to_string(),
            },
            Allowed::Positive => format!("a finite number > 0{u}"),
            Allowed::Integer(lo, hi) => format!("a whole number in [{lo}, {hi}]"),
            Allowed::Rule(rule) => format!("a finite number{u}: {rule}"),
            Allowed::Choice(names) => format!("one of {}", names.join(", ")),
            Allowed::Flag => "true or false".to_string(),
            Allowed::Text => "text".to_string(),
            Allowed::Numbers(shape) => shape.to_string(),
        }
    }
}

/// Metadata of one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    /// Dotted path in a scenario file.
    pub path: &'static str,
    /// Symbol as in the paper or docs/MODEL.md.
    pub symbol: &'static str,
    /// SI unit (`-` for dimensionless, empty for text and flags).
    pub unit: &'static str,
    /// Allowed values.
    pub allowed: Allowed,
    /// Meaning.
    pub description: &'static str,
    /// Where the default comes from (a section of the repository's docs, or the paper).
    pub source: &'static str,
    /// For a key of a tagged section: the `kind` it belongs to (several kinds' keys name them
    /// all, `half|full`).
    pub variant: Option<&'static str>,
}

impl ParamInfo {
    /// Whether the key belongs to a section of kind `kind` (every key of an untagged section
    /// does).
    pub fn of_kind(&self, kind: Option<&str>) -> bool {
        match self.variant {
            None => true,
            Some(v) => kind.is_some_and(|k| v.split('|').any(|x| x == k)),
        }
    }

    /// The kinds it belongs to, in words: `"half" or "full"`.
    pub fn kinds_text(&self) -> String {
        self.variant.map_or(String::new(), |v| format!("\"{}\"", v.replace('|', "\" or \"")))
    }

    /// The unit in words for messages: the SI unit, or the meaning of a dimensionless value.
    pub fn unit_text(&self) -> String {
        match self.unit {
            "" => String::new(),
            "-" => format!("({})", self.description),
            u => u.to_string(),
        }
    }

    /// Checks a numeric value against [`ParamInfo::allowed`] (a rule-bound value only for being
    /// finite); the error names the path, the value with its unit, and the range.
    pub fn check(&self, value: f64) -> Result<()> {
        self.check_as(self.path, value)
    }

    /// [`ParamInfo::check`] for an element `name` of this parameter (e.g. `phase_structure_deg[2]`).
    pub(super) fn check_as(&self, name: &str, value: f64) -> Result<()> {
        let ok = match self.allowed {
            Allowed::Range(lo, hi) => value.is_finite() && value >= lo && value <= hi,
            Allowed::Positive => value.is_finite() && value > 0.0,
            Allowed::Integer(lo, hi) => value.is_finite() && value.fract() == 0.0 && value >= lo as f64 && value <= hi as f64,
            _ => value.is_finite(),
        };
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                name: name.to_string(),
                value: readable(value),
                unit: self.unit_text(),
                expected: self.allowed.describe(self.unit),
            })
        }
    }

    /// An invalid-parameter error for this parameter with `value` and what is `expected`.
    pub fn error(&self, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
        Error::InvalidParameter {
            name: self.path.to_string(),
            value: readable_text(value.to_string()),
            unit: self.unit_text(),
            expected: expected.into(),
        }
    }
}
