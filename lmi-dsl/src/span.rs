//! Source files and byte spans, and the mapping from byte offsets to 1-based line:column.
//!
//! Every span names the file it points into (`FileId`), so diagnostics about `--set`
//! expressions, `--data` files and the built-in prelude render against the right text.

/// Index of a file in a [`SourceSet`].
pub type FileId = u32;

/// A half-open byte range `start..end` in file `file`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Self {
        Span {
            file,
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both (they must be in the same file).
    pub fn to(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// One source text and its line starts.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// 1-based line and column (column counted in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (u32, u32) {
        let offset = offset.min(self.text.len());
        let line = match self.line_starts.binary_search(&offset) {
            Ok(l) => l,
            Err(l) => l - 1,
        };
        let start = self.line_starts[line];
        let col = self.text[start..offset].chars().count() + 1;
        (line as u32 + 1, col as u32)
    }

    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.range()).unwrap_or("")
    }

    /// The whole lines that contain the byte range `lo..hi`: their byte offset in the
    /// text and their 1-based first line number. The renderer shows a diagnostic
    /// against this window instead of the whole file, so that rendering n diagnostics
    /// costs the size of their lines, not n times the file.
    pub fn line_window(&self, lo: usize, hi: usize) -> (std::ops::Range<usize>, usize) {
        let lo = lo.min(self.text.len());
        let hi = hi.clamp(lo, self.text.len());
        let line_of = |off: usize| match self.line_starts.binary_search(&off) {
            Ok(l) => l,
            Err(l) => l - 1,
        };
        let first = line_of(lo);
        let last = line_of(hi);
        let start = self.line_starts[first];
        let end = self
            .line_starts
            .get(last + 1)
            .copied()
            .unwrap_or(self.text.len());
        (start..end, first + 1)
    }
}

/// All the texts a compilation reads: the spec (file 0), `--set` expressions, `--data`
/// files and the prelude.
#[derive(Clone, Debug, Default)]
pub struct SourceSet {
    pub files: Vec<SourceFile>,
}

impl SourceSet {
    pub fn new() -> Self {
        SourceSet::default()
    }

    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        self.files.push(SourceFile::new(name, text));
        (self.files.len() - 1) as FileId
    }

    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id as usize]
    }

    pub fn slice(&self, span: Span) -> &str {
        self.files
            .get(span.file as usize)
            .map(|f| f.slice(span))
            .unwrap_or("")
    }

    pub fn loc(&self, span: Span) -> crate::ir::Loc {
        match self.files.get(span.file as usize) {
            Some(f) => {
                let (line, col) = f.line_col(span.start as usize);
                crate::ir::Loc { line, col }
            }
            None => crate::ir::Loc::default(),
        }
    }
}
