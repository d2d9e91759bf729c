//! "Did you mean ...?": the nearest valid name to a misspelt one.

/// Levenshtein edit distance between two strings (characters, not bytes).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate nearest to `word`, compared case-insensitively with `-` and `_` taken
/// as equal; ties go to the longest common prefix, then to the first.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let norm = |s: &str| s.to_lowercase().replace('-', "_");
    let w = norm(word);
    let prefix = |c: &str| w.chars().zip(c.chars()).take_while(|(a, b)| a == b).count();
    candidates
        .into_iter()
        .map(|c| {
            let n = norm(c);
            (edit_distance(&w, &n), usize::MAX - prefix(&n), c)
        })
        .min_by_key(|(d, p, _)| (*d, *p))
        .map(|(_, _, c)| c)
}

/// A hint naming the nearest candidate: `did you mean `x`?` when it is close,
/// otherwise `the nearest valid name is `x``.
pub fn hint<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let best = nearest(word, candidates)?;
    let d = edit_distance(&word.to_lowercase(), &best.to_lowercase());
    Some(if d <= (word.chars().count() / 3).max(2) {
        format!("did you mean `{best}`?")
    } else {
        format!("the nearest valid name is `{best}`")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("young", "young"), 0);
    }

    #[test]
    fn nearest_names() {
        let keys = ["young", "poisson", "bulk", "shear", "density"];
        assert_eq!(nearest("yung", keys), Some("young"));
        assert_eq!(nearest("densty", keys), Some("density"));
        assert_eq!(nearest("fc", ["sc", "fcc", "hcp"]), Some("fcc"));
        assert_eq!(hint("poison", keys).unwrap(), "did you mean `poisson`?");
        assert!(hint("zzzzzzzzzz", keys).unwrap().starts_with("the nearest"));
        assert_eq!(
            nearest("slope-kind", ["slope_kind", "slope"]),
            Some("slope_kind")
        );
    }
}
