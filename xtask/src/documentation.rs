//! The `documentation/index.html` each FMU carries: what the model is, its licence, and every
//! variable with its causality, type, unit, start value, range and description — generated from
//! the same model description the FMU ships, so the two never disagree.

use model_description::{ModelDescription, ScalarVariable};
use std::fmt::Write as _;

/// Escapes text for HTML.
fn esc(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// An enum variant's name as the standard spells it (`CalculatedParameter` → `calculatedParameter`).
fn fmi_name(variant: &str) -> String {
    let mut c = variant.chars();
    c.next()
        .map(|f| f.to_lowercase().chain(c).collect())
        .unwrap_or_default()
}

/// (type, unit, start, min, max) of a variable, as text.
fn typed(v: &ScalarVariable) -> [String; 5] {
    let num = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
    let int = |x: Option<i32>| x.map(|x| x.to_string()).unwrap_or_default();
    if let Some(r) = &v.real {
        return [
            "Real".into(),
            r.unit.clone().unwrap_or_default(),
            num(r.start),
            num(r.min),
            num(r.max),
        ];
    }
    if let Some(i) = &v.integer {
        return [
            "Integer".into(),
            String::new(),
            int(i.start),
            int(i.min),
            int(i.max),
        ];
    }
    if let Some(b) = &v.boolean {
        let start = b.start.map(|b| b.to_string()).unwrap_or_default();
        return [
            "Boolean".into(),
            String::new(),
            start,
            String::new(),
            String::new(),
        ];
    }
    if let Some(s) = &v.string {
        let start = s.start.clone().unwrap_or_default();
        return [
            "String".into(),
            String::new(),
            start,
            String::new(),
            String::new(),
        ];
    }
    let e = v.enumeration.as_ref();
    [
        "Enumeration".into(),
        String::new(),
        int(e.and_then(|e| e.start)),
        String::new(),
        String::new(),
    ]
}

/// The HTML page of `md`.
pub fn index_html(md: &ModelDescription) -> String {
    let mut h = String::new();
    let name = esc(&md.model_name);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}</title>\n\
         <style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:.25em .5em;text-align:left;vertical-align:top}}\
         th{{background:#eee}}</style></head><body>\n<h1>{name}</h1>\n<p>{}</p>\n",
        esc(md.description.as_deref().unwrap_or_default())
    );
    let _ = write!(
        h,
        "<p>FMI {} co-simulation, model identifier <code>{}</code>, version {}, GUID <code>{}</code>, by {}.</p>\n\
         <p>{}.</p>\n<p>Licence: {} (<a href=\"licenses/\">the texts</a>). The data's provenance: <code>resources/SOURCES.md</code>.</p>\n",
        esc(&md.fmi_version),
        esc(md.co_simulation_identifier().unwrap_or_default()),
        esc(md.version.as_deref().unwrap_or_default()),
        esc(&md.guid),
        esc(md.author.as_deref().unwrap_or_default()),
        esc(md.copyright.as_deref().unwrap_or_default()),
        esc(md.license.as_deref().unwrap_or_default()),
    );
    let _ = writeln!(
        h,
        "<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>"
    );
    for v in &md.model_variables.variables {
        let [kind, unit, start, min, max] = typed(v);
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{kind}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&v.name),
            fmi_name(&format!("{:?}", v.causality)),
            fmi_name(&format!("{:?}", v.variability)),
            esc(&unit),
            esc(&start),
            esc(&min),
            esc(&max),
            esc(v.description.as_deref().unwrap_or_default())
        );
    }
    h.push_str("</table>\n</body></html>\n");
    h
}
