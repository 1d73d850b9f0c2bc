//! "Did you mean …?" for names a user typed: components, variables, parameters.

/// Up to three of `candidates` close to `query`: first those that contain it or that it
/// contains (`mass` → `sprung_mass`), then the most similar by Jaro–Winkler (typos).
pub fn similar<'a>(query: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let q = query.to_lowercase();
    let mut scored: Vec<(f64, &str)> = candidates
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(|c| {
            let l = c.to_lowercase();
            let score = if l.contains(&q) || q.contains(&l) {
                2.0 - (l.len() as f64 - q.len() as f64).abs() / 100.0
            } else {
                strsim::jaro_winkler(&q, &l)
            };
            (score, c)
        })
        .filter(|(s, _)| *s >= 0.8)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    scored.dedup_by(|a, b| a.1 == b.1);
    scored.into_iter().take(3).map(|(_, c)| c).collect()
}

/// `; did you mean "a", "b" or "c"?`, or nothing when no name is close.
pub fn did_you_mean<'a>(query: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let close = similar(query, candidates);
    let quoted: Vec<String> = close.iter().map(|c| format!("\"{c}\"")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => format!("; did you mean {one}?"),
        [init @ .., last] => format!("; did you mean {} or {last}?", init.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_and_typos_are_suggested_and_strangers_are_not() {
        let names = ["sprung_mass", "unsprung_mass_rear", "wheel_radius", "grade"];
        assert_eq!(similar("mass", names)[0], "sprung_mass");
        assert_eq!(similar("wheel_radus", names), ["wheel_radius"]);
        assert!(similar("xyzzy", names).is_empty());
        assert_eq!(did_you_mean("xyzzy", names), "");
        assert_eq!(did_you_mean("grad", names), "; did you mean \"grade\"?");
        assert!(did_you_mean("mass", names).contains(" or "));
    }
}
