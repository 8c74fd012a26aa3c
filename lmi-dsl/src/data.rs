//! Parameter values from outside the spec: `--set NAME=EXPR` and `--data FILE.json`.
//!
//! Input: the texts (the caller reads files; this crate does no file access). Output:
//! [`Overrides`] for the elaborator, and diagnostics pointing into those texts.
//! A JSON data file is an object mapping names to a number (scalar), an array of numbers
//! (a column vector) or an array of rows (a matrix); `FILE.json#/member/...` selects a
//! member with a JSON pointer (e.g. `#/data` for the shared benchmark instances).
//! A `--set` expression is only parsed here: `resolve` checks its names in the scope of
//! the param it sets, exactly as if it were the param's value in the spec.

use crate::affine::Mat;
use crate::diagnostics::{Diagnostic, codes};
use crate::elaborate::{Override, OverrideValue, Overrides};
use crate::span::{FileId, SourceSet, Span};

/// One source of param values, in command-line order.
#[derive(Clone, Debug)]
pub enum ParamSource {
    /// `--set NAME=EXPR`.
    Set { name: String, expr: String },
    /// `--data FILE.json[#/pointer]`: the file's name, its text and the pointer.
    Data {
        file: String,
        text: String,
        pointer: Option<String>,
    },
    /// A numeric value given by a program (a bisection probe, a sweep point), with no
    /// text to parse; its diagnostics point at a generated source `value of NAME`.
    Value { name: String, value: Mat },
}

/// Split `NAME=EXPR` (the argument of `--set`).
pub fn split_set(arg: &str) -> Option<(String, String)> {
    let (n, e) = arg.split_once('=')?;
    let n = n.trim();
    let valid = n
        .chars()
        .enumerate()
        .all(|(i, c)| c == '_' || c.is_alphanumeric() && (i > 0 || !c.is_ascii_digit()));
    if n.is_empty() || !valid {
        return None;
    }
    Some((n.to_string(), e.to_string()))
}

fn key_span(text: &str, file: FileId, key: &str) -> Span {
    let pat = format!("\"{key}\"");
    match text.find(&pat) {
        Some(i) => Span::new(file, i, i + pat.len()),
        None => Span::new(file, 0, 0),
    }
}

fn json_to_mat(v: &serde_json::Value) -> Result<Mat, String> {
    use serde_json::Value as J;
    let num = |x: &J| -> Result<f64, String> {
        x.as_f64()
            .filter(|f| f.is_finite())
            .ok_or_else(|| format!("expected a number, found `{x}`"))
    };
    match v {
        J::Number(_) => Ok(Mat::scalar(num(v)?)),
        J::Array(items) if items.is_empty() => Err("an empty array has no shape".into()),
        J::Array(items) if items.iter().all(|x| x.is_number()) => {
            let data = items.iter().map(num).collect::<Result<Vec<_>, _>>()?;
            Ok(Mat {
                rows: data.len(),
                cols: 1,
                data,
            })
        }
        J::Array(rows) => {
            let mut data = Vec::new();
            let mut cols = None;
            for (i, r) in rows.iter().enumerate() {
                let J::Array(r) = r else {
                    return Err(format!("row {} is not an array of numbers", i + 1));
                };
                if *cols.get_or_insert(r.len()) != r.len() {
                    return Err(format!(
                        "row {} has {} entries, row 1 has {}",
                        i + 1,
                        r.len(),
                        cols.unwrap_or(0)
                    ));
                }
                for x in r {
                    data.push(num(x)?);
                }
            }
            let cols = cols.unwrap_or(0);
            if cols == 0 {
                return Err("a matrix with empty rows has no shape".into());
            }
            Ok(Mat {
                rows: rows.len(),
                cols,
                data,
            })
        }
        other => Err(format!(
            "expected a number, an array or an array of rows, found {}",
            match other {
                J::Null => "null",
                J::Bool(_) => "a boolean",
                J::String(_) => "a string",
                J::Object(_) => "an object",
                _ => "a value",
            }
        )),
    }
}

/// Turn the sources into overrides; `--set` and later files win over earlier ones.
pub fn overrides(sources: &mut SourceSet, params: &[ParamSource]) -> (Overrides, Vec<Diagnostic>) {
    let mut out = Overrides::new();
    let mut diags = Vec::new();
    for p in params {
        match p {
            ParamSource::Set { name, expr } => {
                let file = sources.add(format!("--set {name}"), expr.clone());
                match crate::syntax::parse_expr(expr, file) {
                    Ok(e) => {
                        let span = Span::new(file, 0, expr.len());
                        out.insert(
                            name.clone(),
                            Override {
                                value: OverrideValue::Expr(e),
                                span,
                            },
                        );
                    }
                    Err(d) => diags.push(d),
                }
            }
            ParamSource::Value { name, value } => {
                let shown = shown(value);
                let file = sources.add(format!("value of {name}"), shown.clone());
                out.insert(
                    name.clone(),
                    Override {
                        value: OverrideValue::Matrix(value.clone()),
                        span: Span::new(file, 0, shown.len()),
                    },
                );
            }
            ParamSource::Data {
                file,
                text,
                pointer,
            } => {
                let fid = sources.add(file.clone(), text.clone());
                let root: serde_json::Value = match serde_json::from_str(text) {
                    Ok(v) => v,
                    Err(e) => {
                        let (start, end) =
                            char_at(text, line_col_offset(text, e.line(), e.column()));
                        let mut d = Diagnostic::error(
                            codes::BAD_DATA,
                            format!("`{file}` is not valid JSON: {e}"),
                        )
                        .at(Span::new(fid, start, end), "here");
                        if text.starts_with('\u{feff}') {
                            d = d.with_help(
                                "the file starts with a byte-order mark (U+FEFF), which JSON does not allow: save it as UTF-8 without BOM",
                            );
                        }
                        diags.push(d);
                        continue;
                    }
                };
                let obj = match pointer {
                    Some(ptr) => match root.pointer(ptr) {
                        Some(v) => v,
                        None => {
                            diags.push(
                                Diagnostic::error(
                                    codes::BAD_DATA,
                                    format!("`{file}` has no member `{ptr}`"),
                                )
                                .at(Span::new(fid, 0, 0), ""),
                            );
                            continue;
                        }
                    },
                    None => &root,
                };
                let Some(map) = obj.as_object() else {
                    diags.push(
                        Diagnostic::error(
                            codes::BAD_DATA,
                            format!(
                                "`{file}` must hold a JSON object mapping param names to values"
                            ),
                        )
                        .at(Span::new(fid, 0, text.len().min(1)), ""),
                    );
                    continue;
                };
                let mut keys: Vec<&String> = map.keys().collect();
                keys.sort();
                for k in keys {
                    let span = key_span(text, fid, k);
                    match json_to_mat(&map[k]) {
                        Ok(m) => {
                            out.insert(
                                k.clone(),
                                Override {
                                    value: OverrideValue::Matrix(m),
                                    span,
                                },
                            );
                        }
                        Err(msg) => diags.push(
                            Diagnostic::error(
                                codes::BAD_DATA,
                                format!("bad value for `{k}` in `{file}`: {msg}"),
                            )
                            .at(span, ""),
                        ),
                    }
                }
            }
        }
    }
    (out, diags)
}

/// A value as spec text (`2.5`, `[1, 0; 0, 1]`), for the source a
/// [`ParamSource::Value`]'s diagnostics point at.
fn shown(m: &Mat) -> String {
    use crate::numfmt::fmt_value;
    if m.rows == 1 && m.cols == 1 {
        return fmt_value(m.data[0]);
    }
    let rows: Vec<String> = (0..m.rows)
        .map(|i| {
            (0..m.cols)
                .map(|j| fmt_value(m.data[i * m.cols + j]))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

/// The byte range of the character at (or containing) byte `off`: a span never ends
/// inside a multi-byte character (a BOM, `é`), which the renderer cannot slice.
fn char_at(text: &str, off: usize) -> (usize, usize) {
    let mut start = off.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let end = text[start..]
        .chars()
        .next()
        .map_or(start, |c| start + c.len_utf8());
    (start, end)
}

fn line_col_offset(text: &str, line: usize, col: usize) -> usize {
    let mut off = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            return (off + col.saturating_sub(1)).min(text.len());
        }
        off += l.len();
    }
    text.len()
}
