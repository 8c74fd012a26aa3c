//! The one diagnostic type of the toolkit, its stable codes, and its rendering.
//!
//! Stages create [`Diagnostic`]s and collect them; only the edge (the CLI, the tests)
//! renders them, with [`render`]: rustc-style (source line, caret, labels, help) through
//! `annotate-snippets`, coloured only when asked.
//!
//! Wording rules (STYLE.md): lowercase first word, no trailing period, identifiers in
//! backticks, shapes as `3x2`, "expected …, found …", a `help:` only when the fix is
//! mechanical.

use crate::span::{SourceSet, Span};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Error,
    Warning,
}

/// A secondary or primary label attached to a span.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
    pub primary: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// A stable code from [`codes`], e.g. `E0300`.
    pub code: &'static str,
    pub message: String,
    pub labels: Vec<Label>,
    pub help: Option<String>,
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            labels: Vec::new(),
            help: None,
            notes: Vec::new(),
        }
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message)
        }
    }

    /// Attach the primary span (with an optional label text).
    pub fn at(mut self, span: Span, label: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: label.into(),
            primary: true,
        });
        self
    }

    /// Attach a secondary label.
    pub fn with_label(mut self, span: Span, label: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: label.into(),
            primary: false,
        });
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The primary span, if any.
    pub fn primary_span(&self) -> Option<Span> {
        self.labels
            .iter()
            .find(|l| l.primary)
            .or(self.labels.first())
            .map(|l| l.span)
    }
}

/// Stable diagnostic codes, by stage. The table in `lmi-dsl/README.md` mirrors this list.
pub mod codes {
    // Syntax.
    pub const SYNTAX: &str = "E0100";
    pub const UNTERMINATED_COMMENT: &str = "E0101";
    pub const BAD_NUMBER: &str = "E0102";
    pub const TOO_DEEP: &str = "E0105";
    pub const TOO_LONG: &str = "E0106";
    // Names.
    pub const UNKNOWN_NAME: &str = "E0200";
    pub const DUPLICATE_NAME: &str = "E0201";
    pub const VARIABLE_IN_CONSTANT: &str = "E0202";
    pub const PARAM_NOT_SUPPLIED: &str = "E0203";
    pub const UNKNOWN_FUNCTION: &str = "E0204";
    pub const ARITY: &str = "E0205";
    pub const UNKNOWN_OPTION: &str = "E0206";
    pub const NOT_A_PARAM: &str = "E0207";
    pub const USE_BEFORE_DEFINITION: &str = "E0208";
    pub const BAD_OPTION_VALUE: &str = "E0209";
    pub const BAD_DATA: &str = "E0210";
    pub const TEMPLATE_RECURSION: &str = "E0211";
    pub const EXPANSION_LIMIT: &str = "E0212";
    // Shapes and structure.
    pub const SHAPE_ADD: &str = "E0300";
    pub const SHAPE_MUL: &str = "E0301";
    pub const SHAPE_RELATION: &str = "E0302";
    pub const BLOCK_ROW_HEIGHT: &str = "E0303";
    pub const BLOCK_COL_WIDTH: &str = "E0304";
    pub const BLOCK_UNINFERABLE: &str = "E0305";
    pub const BAD_STAR: &str = "E0306";
    pub const NOT_SQUARE: &str = "E0307";
    pub const NOT_SYMMETRIC: &str = "E0308";
    pub const INDEX_RANGE: &str = "E0309";
    pub const RAGGED_BLOCKS: &str = "E0310";
    pub const ARG_SHAPE: &str = "E0311";
    pub const PARAM_SHAPE: &str = "E0312";
    pub const SCALAR_IN_BLOCK: &str = "E0313";
    pub const NOTHING_TO_SOLVE: &str = "E0314";
    // Linearity and numerics.
    pub const BILINEAR: &str = "E0400";
    pub const NONCONSTANT_OPERAND: &str = "E0401";
    pub const NONCONSTANT_REQUIRED: &str = "E0402";
    pub const BAD_SIZE: &str = "E0403";
    pub const NUMERIC: &str = "E0404";
    pub const OBJECTIVE_SHAPE: &str = "E0405";
    pub const SIZE_LIMIT: &str = "E0406";
    pub const INTERNAL: &str = "E0999";
    // Warnings.
    pub const UNUSED: &str = "W0001";
    pub const NEARLY_SYMMETRIC: &str = "W0002";
    pub const BADLY_SCALED: &str = "W0003";
    pub const STRICT_NO_MARGIN: &str = "W0004";
    pub const CONSTANT_OBJECTIVE: &str = "W0005";
    pub const MARGIN_SWAMPS: &str = "W0006";
    pub const CONSTANT_CONSTRAINT: &str = "W0007";
    pub const STRICT_ZERO_DIAGONAL: &str = "W0008";
}

/// How to render diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderStyle {
    /// No colour: for files, pipes and tests.
    Plain,
    /// ANSI colours: for terminals.
    Color,
}

/// Render diagnostics rustc-style against their sources.
pub fn render(diags: &[Diagnostic], sources: &SourceSet, style: RenderStyle) -> String {
    use annotate_snippets::{AnnotationKind, Group, Level, Renderer, Snippet};
    let renderer = match style {
        RenderStyle::Plain => Renderer::plain(),
        RenderStyle::Color => Renderer::styled(),
    };
    let mut out = String::new();
    for d in diags {
        let level = match d.severity {
            Severity::Error => Level::ERROR,
            Severity::Warning => Level::WARNING,
        };
        // One snippet per file that the labels point into, in order of first mention.
        let mut files: Vec<u32> = Vec::new();
        for l in &d.labels {
            if !files.contains(&l.span.file) {
                files.push(l.span.file);
            }
        }
        let mut group = Group::with_title(level.primary_title(d.message.as_str()).id(d.code));
        for f in files {
            let Some(file) = sources.files.get(f as usize) else {
                continue;
            };
            // Only the lines the labels cover (rendering stays linear in the number of
            // diagnostics), numbered as in the file.
            let clamp = |l: &Label| {
                let mut range = l.span.range();
                range.end = range.end.min(file.text.len());
                range.start = range.start.min(range.end);
                // A span that ends inside a multi-byte character ends after it.
                while !file.text.is_char_boundary(range.end) {
                    range.end += 1;
                }
                while !file.text.is_char_boundary(range.start) {
                    range.start -= 1;
                }
                range
            };
            let labels: Vec<&Label> = d.labels.iter().filter(|l| l.span.file == f).collect();
            let lo = labels.iter().map(|l| clamp(l).start).min().unwrap_or(0);
            let hi = labels.iter().map(|l| clamp(l).end).max().unwrap_or(0);
            let (window, first_line) = file.line_window(lo, hi);
            let mut snippet = Snippet::source(&file.text[window.clone()])
                .line_start(first_line)
                .path(file.name.as_str());
            for l in labels {
                let kind = if l.primary {
                    AnnotationKind::Primary
                } else {
                    AnnotationKind::Context
                };
                let mut range = clamp(l);
                range.start -= window.start;
                range.end -= window.start;
                let ann = if l.message.is_empty() {
                    kind.span(range)
                } else {
                    kind.span(range).label(l.message.as_str())
                };
                snippet = snippet.annotation(ann);
            }
            group = group.element(snippet);
        }
        for n in &d.notes {
            group = group.element(Level::NOTE.message(n.as_str()));
        }
        if let Some(h) = &d.help {
            group = group.element(Level::HELP.message(h.as_str()));
        }
        out.push_str(&renderer.render(&[group]));
        out.push_str("\n\n");
    }
    out
}

/// One line per diagnostic, `file:line:col: severity[code]: message`, for logs and tests.
pub fn render_short(diags: &[Diagnostic], sources: &SourceSet) -> String {
    let mut out = String::new();
    for d in diags {
        let sev = match d.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        match d.primary_span() {
            Some(span) => {
                let loc = sources.loc(span);
                let name = sources
                    .files
                    .get(span.file as usize)
                    .map(|f| f.name.as_str())
                    .unwrap_or("?");
                out.push_str(&format!(
                    "{name}:{}:{}: {sev}[{}]: {}\n",
                    loc.line, loc.col, d.code, d.message
                ));
            }
            None => out.push_str(&format!("{sev}[{}]: {}\n", d.code, d.message)),
        }
    }
    out
}

/// Edit distance with adjacent transpositions (optimal string alignment), for "did you
/// mean" hints: `alpah` is one edit from `alpha`.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, v) in d[0].iter_mut().enumerate() {
        *v = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[n][m]
}

/// The closest candidate within a small edit distance (case-insensitive matches first).
/// Names longer than this get no "did you mean" suggestion (see [`did_you_mean`]).
pub const SUGGEST_MAX_CHARS: usize = 64;

pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    // The cost is bounded: an edit distance is computed only for names of at most
    // SUGGEST_MAX_CHARS characters whose lengths differ by at most the limit (the
    // distance is at least the difference), so a 20 000-character name costs nothing.
    let len = name.chars().count();
    if len > SUGGEST_MAX_CHARS {
        return None;
    }
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let clen = c.chars().count();
        if clen > SUGGEST_MAX_CHARS || clen.abs_diff(len) > len / 3 && c.to_lowercase() != lower {
            continue;
        }
        let d = if c.to_lowercase() == lower {
            0
        } else {
            edit_distance(name, c)
        };
        // One edit per three characters: short names only match case-insensitively.
        let limit = name.chars().count() / 3;
        if d <= limit && best.is_none_or(|(bd, bc)| d < bd || (d == bd && c < bc)) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}
