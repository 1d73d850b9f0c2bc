//! How values that XML Schema types differently from serde are written and read.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes an xs:double compactly and so that it reads back to the same bits.
pub fn write_f64<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(x) => s.serialize_str(&double(*x)),
        None => s.serialize_none(),
    }
}

/// Shortest round-trip text for an xs:double: plain for ordinary magnitudes, exponent otherwise.
pub fn double(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.into()
    } else if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Reads a space-separated list of 1-based indices (`dependencies`); an empty string is an empty list.
pub fn read_indices<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<u32>>, D::Error> {
    let text: Option<String> = Option::deserialize(d)?;
    text.map(|t| {
        t.split_whitespace()
            .map(|s| s.parse::<u32>().map_err(serde::de::Error::custom))
            .collect()
    })
    .transpose()
}

/// Writes a list of indices space-separated (empty list → `""`, meaning "depends on nothing").
pub fn write_indices<S: Serializer>(v: &Option<Vec<u32>>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(list) => s.serialize_str(
            &list
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(" "),
        ),
        None => s.serialize_none(),
    }
}

/// Reads a space-separated list of words (`dependenciesKind`).
pub fn read_words<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<String>>, D::Error> {
    let text: Option<String> = Option::deserialize(d)?;
    Ok(text.map(|t| t.split_whitespace().map(str::to_owned).collect()))
}

/// Writes a list of words space-separated.
pub fn write_words<S: Serializer>(v: &Option<Vec<String>>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(list) => s.serialize_str(&list.join(" ")),
        None => s.serialize_none(),
    }
}
