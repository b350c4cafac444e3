//! Reading a scene: the TOML text parsed (serde with `deny_unknown_fields`), `--set`
//! overrides applied through the parameter table, and every error located at its key's line and
//! column.

use super::*;

/// The text of a `what` file ("scene", "sweep"); the error names the file.
pub(crate) fn read_text(path: &Path, what: &str) -> Result<String, SceneError> {
    std::fs::read_to_string(path).map_err(|e| SceneError {
        file: path.display().to_string(),
        position: None,
        key: None,
        message: format!("cannot read the {what} file: {e}"),
    })
}

/// The 1-based line and column of a byte offset in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    LineIndex::new(text).at(offset)
}

/// The byte offsets where the lines of a text start, for turning many offsets into lines and
/// columns with one pass over the text (a sweep's `[[config]]` tables: a scan from the start
/// for each was quadratic).
pub(crate) struct LineIndex {
    starts: Vec<usize>,
    len: usize,
}

impl LineIndex {
    /// The index of `text`.
    pub(crate) fn new(text: &str) -> Self {
        let starts = std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect();
        LineIndex { starts, len: text.len() }
    }

    /// The 1-based line and column (in bytes) of byte `offset` (clamped to the text).
    pub(crate) fn at(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.len);
        let line = self.starts.partition_point(|&s| s <= offset);
        (line, offset - self.starts[line - 1] + 1)
    }
}

/// Finds the byte span of the value at a dotted path such as `resolution.dx` or `block[1].max`.
pub(crate) fn locate(text: &str, path: &str) -> Option<std::ops::Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let parts: Vec<&str> = path.split('.').collect();
    let mut span = None;
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.find('[') {
            Some(b) => (&part[..b], part[b + 1..part.len() - 1].parse::<usize>().ok()),
            None => (*part, None),
        };
        let (_, value) = table.iter().find(|(key, _)| key.get_ref().as_ref() == name)?;
        let mut value = value;
        if let Some(ix) = index {
            match value.get_ref() {
                DeValue::Array(a) => value = a.get(ix)?,
                _ => return None,
            }
        }
        span = Some(value.span());
        if k + 1 < parts.len() {
            match value.get_ref() {
                DeValue::Table(t) => table = t,
                _ => return span,
            }
        }
    }
    span
}

/// The dotted key path (`block[0].max`) of the innermost value whose span holds byte `offset`
/// (or whose key starts there), for naming the key in a parse error; `None` when the text does
/// not parse as TOML or no key holds the offset.
pub(super) fn key_at(text: &str, offset: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    pub(super) fn walk(t: &DeTable, offset: usize, path: String) -> Option<String> {
        for (k, v) in t.iter() {
            let name = if path.is_empty() { k.get_ref().to_string() } else { format!("{path}.{}", k.get_ref()) };
            let (ks, vs) = (k.span(), v.span());
            if ks.contains(&offset)
                || (vs.contains(&offset) && !matches!(v.get_ref(), DeValue::Table(_) | DeValue::Array(_)))
            {
                return Some(name);
            }
            match v.get_ref() {
                DeValue::Table(inner)
                    if vs.contains(&offset) || inner.iter().any(|(ik, _)| ik.span().start <= offset) =>
                {
                    if let Some(found) = walk(inner, offset, name.clone()) {
                        return Some(found);
                    }
                }
                DeValue::Array(items) => {
                    for (ix, item) in items.iter().enumerate() {
                        let iname = format!("{name}[{ix}]");
                        if let DeValue::Table(inner) = item.get_ref()
                            && let Some(found) = walk(inner, offset, iname.clone())
                        {
                            return Some(found);
                        }
                        if item.span().contains(&offset) {
                            // A table of an array (`[[zone]]`) is named with its index.
                            let table = matches!(item.get_ref(), DeValue::Table(_));
                            return Some(if table { iname } else { name.clone() });
                        }
                    }
                    if vs.contains(&offset) {
                        return Some(name);
                    }
                }
                _ => {}
            }
        }
        None
    }
    let doc = DeTable::parse(text).ok()?;
    walk(doc.get_ref(), offset, String::new())
}

/// A shape error in a wall's, body's or zone's table (their shape is flattened into the table,
/// so serde reports it at the table, and an unknown shape with every shape of the scene):
/// the `shape` key and the message naming the element's own shapes.
fn shape_error(key: &str, message: &str) -> Option<(String, String)> {
    let table = key.strip_suffix(".shape").unwrap_or(key);
    if table.contains('.') {
        return None; // a key inside the table (`body[0].motion.law`), not its shape
    }
    let (element, allowed) = super::Shape::taken_by(table)?;
    let shape_key = format!("{table}.shape");
    let message = if let Some(rest) = message.strip_prefix("unknown variant `") {
        let name = rest.split_once('`')?.0;
        format!("`{shape_key}` = {}", super::shape::not_a_shape_for(name, element, allowed))
    } else if message.contains("is not a shape for") {
        format!("`{shape_key}` = {message}")
    } else {
        return None;
    };
    Some((shape_key, message))
}

/// The key written at byte `offset` (`dx` in `dx = 0.02`, `fluid` in `[fluid]`), for errors in
/// text that does not parse as TOML (a duplicate key).
pub(super) fn bare_key_at(text: &str, offset: usize) -> Option<String> {
    let rest = text.get(offset..)?.trim_start_matches(['[', ' ']);
    let key: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')).collect();
    (!key.is_empty()).then_some(key)
}

/// The first float literal in the document that is not finite (`nan`, `inf`, `-inf`): its dotted
/// key path (`wall[0].max[0]`), its text and its byte span. Every number a scene holds is a
/// length, a speed, a coefficient or a time, so none may be non-finite.
pub(super) fn non_finite(text: &str) -> Option<(String, String, std::ops::Range<usize>)> {
    use toml::de::{DeTable, DeValue};
    pub(super) fn walk(
        v: &toml::Spanned<DeValue<'_>>,
        path: String,
    ) -> Option<(String, String, std::ops::Range<usize>)> {
        match v.get_ref() {
            DeValue::Float(f) if f.as_str().contains("nan") || f.as_str().contains("inf") => {
                Some((path, f.as_str().to_string(), v.span()))
            }
            DeValue::Array(a) => a.iter().enumerate().find_map(|(i, e)| walk(e, format!("{path}[{i}]"))),
            DeValue::Table(t) => table(t, &path),
            _ => None,
        }
    }
    pub(super) fn table(t: &DeTable<'_>, prefix: &str) -> Option<(String, String, std::ops::Range<usize>)> {
        t.iter().find_map(|(k, v)| {
            let key = k.get_ref().as_ref();
            walk(v, if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") })
        })
    }
    let doc = DeTable::parse(text).ok()?;
    table(doc.get_ref(), "")
}

impl SceneSource {
    /// Reads and parses a scene file (no validation yet).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let mut src = Self::parse(&read_text(path, "scene")?, &path.display().to_string())?;
        src.path = Some(path.to_path_buf());
        Ok(src)
    }

    /// Parses scene text; `file` labels messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| {
            let mut key = e.span().and_then(|s| key_at(text, s.start).or_else(|| bare_key_at(text, s.start)));
            let mut message = e.message().trim().to_string();
            // A wall's, body's or zone's shape lists only its own keys: add the table's.
            let own = match key.as_deref() {
                Some(k) if k.starts_with("wall[") => Some(WallCfg::OWN_KEYS),
                Some(k) if k.starts_with("body[") => Some(BodyCfg::OWN_KEYS),
                Some(k) if k.starts_with("zone[") => Some(ZoneCfg::OWN_KEYS),
                _ => None,
            };
            if let Some(own) = own.filter(|_| message.starts_with("unknown field")) {
                message = format!("{message} (for this shape), or {}", own.join(", "));
                if key.as_deref().is_some_and(|k| k.starts_with("zone[")) && message.contains("field `attach`") {
                    message.push_str(
                        "; `attach` (a wall's index) is no longer read: give the wall a name (`name = \"...\"` \
                         in its `[[wall]]`) and write `wall = \"NAME\"` in the zone",
                    );
                }
            }
            let mut position = e.span().map(|s| line_col(text, s.start));
            // serde reports an unknown key of a flattened table at the table: point at the key.
            if let Some(table) = own.and(key.clone())
                && let Some(name) =
                    message.strip_prefix("unknown field `").and_then(|r| r.split_once('`')).map(|r| r.0.to_string())
                && let Some(span) = locate(text, &format!("{table}.{name}"))
            {
                position = Some(line_col(text, span.start));
                message = format!("`{table}`: {message}");
                key = Some(format!("{table}.{name}"));
            }
            if let Some((k, m)) = key.as_deref().and_then(|k| shape_error(k, &message)) {
                position = locate(text, &k).map(|s| line_col(text, s.start)).or(position);
                (key, message) = (Some(k), m);
            }
            SceneError {
                file: file.to_string(),
                position,
                // Name the key when serde's message does not ("invalid type: ...").
                message: match &key {
                    Some(k) if !message.contains(k.rsplit('.').next().unwrap_or(k)) => format!("`{k}`: {message}"),
                    _ => message,
                },
                key,
            }
        })?;
        if let Some((key, literal, span)) = non_finite(text) {
            return Err(SceneError {
                file: file.to_string(),
                position: Some(line_col(text, span.start)),
                key: Some(key.clone()),
                message: format!("`{key}` = {literal}: expected a finite number"),
            });
        }
        Ok(SceneSource {
            scene,
            file: file.to_string(),
            text: text.to_string(),
            overridden: vec![],
            replaced: vec![],
            path: None,
        })
    }

    /// Applies `key=value` overrides through the parameter declarations (same checks as the
    /// file): each a [`SceneEdit::Set`].
    pub fn apply_sets(&mut self, sets: &[String]) -> Result<(), SceneError> {
        for s in sets {
            self.apply(&SceneEdit::parse_set(s)?)?;
        }
        Ok(())
    }

    /// An error located at `key` (in the file, or on the command line if it was overridden).
    pub fn error_at(&self, key: &str, message: String) -> SceneError {
        if let Some(by) = self.replaced_by(key) {
            return SceneError { file: by.to_string(), position: None, key: Some(key.into()), message };
        }
        let top = key.split(['.', '[']).next().unwrap_or(key);
        if self.overridden.iter().any(|k| k == key || k.starts_with(&format!("{top}.")))
            && locate(&self.text, key).is_none()
        {
            return SceneError { file: "--set".into(), position: None, key: Some(key.into()), message };
        }
        let span = locate(&self.text, key).or_else(|| {
            // Fall back to the enclosing table.
            key.rsplit_once('.').and_then(|(parent, _)| locate(&self.text, parent))
        });
        SceneError {
            file: self.file.clone(),
            position: span.map(|s| line_col(&self.text, s.start)),
            key: Some(key.into()),
            message,
        }
    }
}

#[cfg(test)]
mod line_tests {
    use super::LineIndex;

    #[test]
    fn the_line_index_gives_the_line_and_byte_column_of_every_offset() {
        let text = "a = 1\n\n[b]\nc = \"é\"\nlast";
        let index = LineIndex::new(text);
        for offset in 0..=text.len() + 3 {
            // Counted directly: the newlines before the offset, and the bytes since the last one.
            let before = &text.as_bytes()[..offset.min(text.len())];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            let col = before.len() - before.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1) + 1;
            assert_eq!(index.at(offset), (line, col), "offset {offset}");
        }
    }
}
