//! Setting scene fields by dotted path in the base scene's text, keeping its comments and layout
//! (`toml_edit`), so a run's scene is the base with only the swept values changed.

use super::error::split_index;
use toml_edit::{DocumentMut, Item, Table, Value};

/// Why a dotted-path edit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    /// The base text does not parse.
    #[error("the base scene is not TOML: {0}")]
    NotToml(String),
    /// The path is empty.
    #[error("empty path")]
    EmptyPath,
    /// A segment is neither `name` nor `name[i]`.
    #[error("bad segment `{0}`")]
    BadSegment(String),
    /// An indexed segment names a key the base lacks.
    #[error("`{path}`: `{key}` does not exist, so `{segment}` cannot be indexed")]
    MissingIndexed {
        /// The dotted path.
        path: String,
        /// The missing key.
        key: String,
        /// The indexed segment.
        segment: String,
    },
    /// An index past an array of tables' end, or a key that is no array of tables.
    #[error("`{path}`: `{key}` has no element {index} (or is not an array of tables)")]
    NoTableElement {
        /// The dotted path.
        path: String,
        /// The key.
        key: String,
        /// The index.
        index: usize,
    },
    /// A segment on the way is a value.
    #[error("`{path}`: `{segment}` is a value, not a table")]
    NotATable {
        /// The dotted path.
        path: String,
        /// The segment.
        segment: String,
    },
    /// The last segment indexes something that is no array.
    #[error("`{path}`: `{key}` is not an array in the base scene")]
    NotAnArray {
        /// The dotted path.
        path: String,
        /// The key.
        key: String,
    },
    /// The index is past the array's end.
    #[error("`{path}`: `{key}` has {len} elements, no [{index}]")]
    IndexOutOfRange {
        /// The dotted path.
        path: String,
        /// The key.
        key: String,
        /// The array's length.
        len: usize,
        /// The index asked for.
        index: usize,
    },
    /// A fractional (or huge) number for an integer field.
    #[error("`{path}` is an integer in the base scene; the sweep gave {value}")]
    NotAnInteger {
        /// The dotted path.
        path: String,
        /// The value given.
        value: f64,
    },
    /// The value has no TOML text.
    #[error("`{path}`: cannot write {text}: {reason}")]
    Unwritable {
        /// The dotted path.
        path: String,
        /// The value as text.
        text: String,
        /// The parser's words.
        reason: String,
    },
}

impl EditError {
    /// The dotted path the error is about, where it names one.
    pub fn path(&self) -> Option<&str> {
        match self {
            EditError::NotToml(_) | EditError::EmptyPath | EditError::BadSegment(_) => None,
            EditError::MissingIndexed { path, .. }
            | EditError::NoTableElement { path, .. }
            | EditError::NotATable { path, .. }
            | EditError::NotAnArray { path, .. }
            | EditError::IndexOutOfRange { path, .. }
            | EditError::NotAnInteger { path, .. }
            | EditError::Unwritable { path, .. } => Some(path),
        }
    }
}

/// Why a dotted scene path is malformed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathSyntaxError {
    /// A segment is neither `name` nor `name[index]`.
    #[error("`{path}`: segment `{segment}` is not `name` or `name[index]`")]
    BadSegment {
        /// The dotted path.
        path: String,
        /// The segment.
        segment: String,
    },
    /// A segment's name is empty or holds other characters than letters, digits and `_`.
    #[error("`{path}`: expected a dotted scene path like `kinematics.theta_t.constant_deg`")]
    NotAName {
        /// The dotted path.
        path: String,
    },
}

/// Checks a dotted scene path's syntax: segments of letters, digits and `_`, each optionally
/// indexed `[i]` (whether the scene has the field is [`apply`]'s and the validation's to say).
pub fn check_path(path: &str) -> Result<(), PathSyntaxError> {
    for seg in path.split('.') {
        let (key, _) = split_index(seg).ok_or_else(|| PathSyntaxError::BadSegment {
            path: path.to_string(),
            segment: seg.to_string(),
        })?;
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(PathSyntaxError::NotAName {
                path: path.to_string(),
            });
        }
    }
    Ok(())
}

/// The base scene text with every `(path, value)` set. Missing tables on the way are created
/// (`aero.effects.damming.enabled` in a base without `[aero.effects]`); an index must name an
/// existing element. A number goes in with the type of the value it replaces: an integral
/// float into an integer field becomes an integer, a fractional one is an error.
pub fn apply(base_src: &str, assignments: &[(&str, &toml::Value)]) -> Result<String, EditError> {
    apply_with(base_src, assignments, Integers::Kept)
}

/// What a fractional number does to an integer it replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Integers {
    /// It is an error ([`EditError::NotAnInteger`]).
    Kept,
    /// It is written as a float (the validation judges it).
    Loose,
}

fn apply_with(
    base_src: &str,
    assignments: &[(&str, &toml::Value)],
    integers: Integers,
) -> Result<String, EditError> {
    let mut doc: DocumentMut = base_src
        .parse()
        .map_err(|e: toml_edit::TomlError| EditError::NotToml(e.to_string()))?;
    for (path, value) in assignments {
        set(doc.as_table_mut(), path, value, integers)?;
    }
    Ok(doc.to_string())
}

/// The scene `base_src` (read as the file `path`) with every `(path, value)` set, validated.
/// An integer literal in the base may stand for a float field (`cycles = 3`): a fractional value
/// replacing it is written as a float when the scene then validates, and is
/// [`EditError::NotAnInteger`] when it does not (`wing.strips = 2.5`). Used by the sweep's runs
/// and the Python package's `Scene.with_edits`.
pub fn edited_scene(
    path: &std::path::Path,
    base_src: &str,
    assignments: &[(&str, &toml::Value)],
) -> Result<(super::Scene, String), EditedSceneError> {
    let text = match apply(base_src, assignments) {
        Err(strict @ EditError::NotAnInteger { .. }) => {
            let loose = apply_with(base_src, assignments, Integers::Loose)?;
            match super::Scene::parse(path, &loose) {
                Ok(scene) => return Ok((scene, loose)),
                Err(_) => return Err(strict.into()),
            }
        }
        other => other?,
    };
    let scene = super::Scene::parse(path, &text)?;
    Ok((scene, text))
}

/// Why an edited scene could not be made.
#[derive(Debug, thiserror::Error)]
pub enum EditedSceneError {
    /// A value cannot be written into the base scene's text.
    #[error(transparent)]
    Edit(#[from] EditError),
    /// The edited scene does not validate.
    #[error(transparent)]
    Scene(#[from] super::SceneError),
}

fn set(
    root: &mut Table,
    path: &str,
    value: &toml::Value,
    integers: Integers,
) -> Result<(), EditError> {
    let segments: Vec<&str> = path.split('.').collect();
    let (last, parents) = segments.split_last().ok_or(EditError::EmptyPath)?;
    let mut table: &mut dyn toml_edit::TableLike = root;
    for seg in parents {
        let (key, index) =
            split_index(seg).ok_or_else(|| EditError::BadSegment(seg.to_string()))?;
        if !table.contains_key(key) {
            if index.is_some() {
                return Err(EditError::MissingIndexed {
                    path: path.into(),
                    key: key.into(),
                    segment: seg.to_string(),
                });
            }
            let mut t = Table::new();
            t.set_implicit(true);
            table.insert(key, Item::Table(t));
        }
        let mut item = table.get_mut(key).expect("present or inserted above");
        if let Some(i) = index {
            item = index_item(item, i).ok_or_else(|| EditError::NoTableElement {
                path: path.into(),
                key: key.into(),
                index: i,
            })?;
        }
        table = item
            .as_table_like_mut()
            .ok_or_else(|| EditError::NotATable {
                path: path.into(),
                segment: seg.to_string(),
            })?;
    }
    let (key, index) = split_index(last).ok_or_else(|| EditError::BadSegment(last.to_string()))?;
    match index {
        None => {
            let old = table.get(key).and_then(Item::as_value);
            let new = typed_like(old, value, path, integers)?;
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
                .ok_or_else(|| EditError::NotAnArray {
                    path: path.into(),
                    key: key.into(),
                })?;
            let old = array.get(i).ok_or_else(|| EditError::IndexOutOfRange {
                path: path.into(),
                key: key.into(),
                len: array.len(),
                index: i,
            })?;
            let new = typed_like(Some(old), value, path, integers)?;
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
fn typed_like(
    old: Option<&Value>,
    value: &toml::Value,
    path: &str,
    integers: Integers,
) -> Result<Value, EditError> {
    Ok(match (old, value) {
        (Some(Value::Integer(_)), toml::Value::Float(f)) => {
            let integral = f.fract() == 0.0 && f.is_finite() && f.abs() <= 9.0e15;
            if !integral && integers == Integers::Loose {
                return Ok(Value::from(*f));
            }
            if !integral {
                return Err(EditError::NotAnInteger {
                    path: path.into(),
                    value: *f,
                });
            }
            Value::from(*f as i64)
        }
        (_, toml::Value::Float(f)) => Value::from(*f),
        (_, toml::Value::Integer(n)) => Value::from(*n),
        (_, toml::Value::Boolean(b)) => Value::from(*b),
        (_, toml::Value::String(s)) => Value::from(s.as_str()),
        (_, other) => {
            let text = other.to_string();
            text.parse::<Value>().map_err(|e| EditError::Unwritable {
                path: path.into(),
                text: text.clone(),
                reason: e.to_string(),
            })?
        }
    })
}
