//! Places in a TOML source: the line and column of a byte offset, and of a field named by its
//! dotted path, for errors that point at the text a user wrote (scenes, wing descriptions).

/// Line and column (1-based) of a byte offset.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let before = &src[..offset.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Locates a dotted path (`run.dt_s`, `wing.planform.points_m`, `parameter[1].values`) in the
/// source, returning the position of its value (or of its key when the value has no span).
/// A segment `name[i]` picks element `i` of an array or array of tables.
pub fn locate(src: &str, path: &str) -> Option<(usize, usize)> {
    let doc = toml_edit::Document::parse(src).ok()?;
    let mut item: &toml_edit::Item = doc.as_item();
    let mut span = None;
    for segment in path.split('.') {
        let (key, index) = split_index(segment)?;
        let table = item.as_table_like()?;
        let (k, v) = table.get_key_value(key)?;
        span = v.span().or_else(|| k.span());
        item = v;
        if let Some(i) = index {
            if item.is_array_of_tables() {
                item = item.get(i)?;
                span = item.span().or(span);
            } else {
                let value = item.as_array()?.get(i)?;
                return value.span().or(span).map(|s| line_col(src, s.start));
            }
        }
    }
    span.map(|s| line_col(src, s.start))
}

/// Splits `name[3]` into `("name", Some(3))` and `name` into `("name", None)`.
pub fn split_index(segment: &str) -> Option<(&str, Option<usize>)> {
    match segment.split_once('[') {
        None => Some((segment, None)),
        Some((key, rest)) => {
            let i = rest.strip_suffix(']')?.parse().ok()?;
            Some((key, Some(i)))
        }
    }
}
