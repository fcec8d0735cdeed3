//! Setting scene fields by dotted path in the base scene's text, keeping its comments and layout
//! (`toml_edit`), so a run's scene is the base with only the swept values changed.

use super::error::split_index;
use toml_edit::{DocumentMut, Item, Table, Value};

/// The base scene text with every `(path, value)` set. Missing tables on the way are created
/// (`aero.effects.damming.enabled` in a base without `[aero.effects]`); an index must name an
/// existing element. A number goes in with the type of the value it replaces: an integral
/// float into an integer field becomes an integer, a fractional one is an error.
pub fn apply(base_src: &str, assignments: &[(&str, &toml::Value)]) -> Result<String, String> {
    let mut doc: DocumentMut = base_src
        .parse()
        .map_err(|e| format!("the base scene is not TOML: {e}"))?;
    for (path, value) in assignments {
        set(doc.as_table_mut(), path, value)?;
    }
    Ok(doc.to_string())
}

fn set(root: &mut Table, path: &str, value: &toml::Value) -> Result<(), String> {
    let segments: Vec<&str> = path.split('.').collect();
    let (last, parents) = segments.split_last().ok_or("empty path")?;
    let mut table: &mut dyn toml_edit::TableLike = root;
    for seg in parents {
        let (key, index) = split_index(seg).ok_or_else(|| format!("bad segment `{seg}`"))?;
        if !table.contains_key(key) {
            if index.is_some() {
                return Err(format!(
                    "`{path}`: `{key}` does not exist, so `{seg}` cannot be indexed"
                ));
            }
            let mut t = Table::new();
            t.set_implicit(true);
            table.insert(key, Item::Table(t));
        }
        let mut item = table.get_mut(key).expect("present or inserted above");
        if let Some(i) = index {
            item = index_item(item, i).ok_or_else(|| {
                format!("`{path}`: `{key}` has no element {i} (or is not an array of tables)")
            })?;
        }
        table = item
            .as_table_like_mut()
            .ok_or_else(|| format!("`{path}`: `{seg}` is a value, not a table"))?;
    }
    let (key, index) = split_index(last).ok_or_else(|| format!("bad segment `{last}`"))?;
    match index {
        None => {
            let old = table.get(key).and_then(Item::as_value);
            let new = typed_like(old, value, path)?;
            match table.get_mut(key).and_then(Item::as_value_mut) {
                Some(slot) => {
                    let decor = slot.decor().clone();
                    *slot = new;
                    *slot.decor_mut() = decor;
                }
                None => {
                    table.insert(key, Item::Value(new));
                }
            }
        }
        Some(i) => {
            let array = table
                .get_mut(key)
                .and_then(Item::as_array_mut)
                .ok_or_else(|| format!("`{path}`: `{key}` is not an array in the base scene"))?;
            let old = array.get(i).ok_or_else(|| {
                format!("`{path}`: `{key}` has {} elements, no [{i}]", array.len())
            })?;
            let new = typed_like(Some(old), value, path)?;
            array.replace(i, new);
        }
    }
    Ok(())
}

fn index_item(item: &mut Item, i: usize) -> Option<&mut Item> {
    if item.is_array_of_tables() {
        item.get_mut(i)
    } else {
        None
    }
}

/// `value` as a TOML value of the type `old` has (integer stays integer).
fn typed_like(old: Option<&Value>, value: &toml::Value, path: &str) -> Result<Value, String> {
    Ok(match (old, value) {
        (Some(Value::Integer(_)), toml::Value::Float(f)) => {
            if f.fract() != 0.0 || !f.is_finite() || f.abs() > 9.0e15 {
                return Err(format!(
                    "`{path}` is an integer in the base scene; the sweep gave {f}"
                ));
            }
            Value::from(*f as i64)
        }
        (_, toml::Value::Float(f)) => Value::from(*f),
        (_, toml::Value::Integer(n)) => Value::from(*n),
        (_, toml::Value::Boolean(b)) => Value::from(*b),
        (_, toml::Value::String(s)) => Value::from(s.as_str()),
        (_, other) => {
            let text = other.to_string();
            text.parse::<Value>()
                .map_err(|e| format!("`{path}`: cannot write {text}: {e}"))?
        }
    })
}
