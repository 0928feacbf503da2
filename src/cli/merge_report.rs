//! What `auvlab merge` says when the parts do not hold every run exactly once: which runs,
//! which files, and what to do about it.

use std::path::PathBuf;

use super::journal::Header;

/// Most index ranges or shards listed in one message.
const LISTED: usize = 12;

/// `0-3, 7, 9-12`, with at most [`LISTED`] ranges and a count of the rest.
fn ranges(sorted: &[usize]) -> String {
    let mut groups: Vec<(usize, usize)> = Vec::new();
    for &i in sorted {
        match groups.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => groups.push((i, i)),
        }
    }
    let mut text: Vec<String> = groups
        .iter()
        .take(LISTED)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    if groups.len() > LISTED {
        text.push(format!("… ({} more ranges)", groups.len() - LISTED));
    }
    text.join(", ")
}

/// Runs found in more than one part: `(index, first part, second part)`.
pub(super) fn duplicated(twice: &[(usize, usize, usize)], parts: &[PathBuf]) -> String {
    let listed: Vec<String> = twice
        .iter()
        .take(LISTED)
        .map(|&(i, a, b)| {
            let (a, b) = (parts[a].display(), parts[b].display());
            if a.to_string() == b.to_string() {
                format!("{i} (twice in {a})")
            } else {
                format!("{i} (in {a} and {b})")
            }
        })
        .collect();
    let more = twice.len().saturating_sub(LISTED);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!(
        "{} runs are in more than one part: {}{more}; was a part given twice, or two parts of \
         the same shard?",
        twice.len(),
        listed.join(", ")
    )
}

/// Runs in no part, with, for sharded parts, which shards they belong to and whether a part
/// of that shard was given (incomplete: continue it with `--resume`) or not.
pub(super) fn missing(
    missing: &[usize],
    runs: usize,
    parts: &[PathBuf],
    headers: &[Header],
    torn: &[usize],
) -> String {
    let mut msg = format!(
        "{} of {runs} runs are in none of the parts (indices from 0): {}",
        missing.len(),
        ranges(missing)
    );
    let shards: Vec<Option<super::journal::Shard>> =
        headers.iter().map(|h| h.shard().ok()).collect();
    let n = shards.first().copied().flatten().map(|s| s.n);
    if let Some(n) = n.filter(|_| shards.iter().all(|s| s.map(|s| s.n) == n)) {
        let mut ks: Vec<usize> = missing.iter().map(|i| i % n + 1).collect();
        ks.sort_unstable();
        ks.dedup();
        for &k in ks.iter().take(LISTED) {
            let given: Vec<String> = parts
                .iter()
                .zip(&shards)
                .filter(|(_, s)| s.map(|s| s.k) == Some(k))
                .map(|(p, _)| p.display().to_string())
                .collect();
            msg.push_str(&if given.is_empty() {
                format!("; shard {k}/{n}: no part given")
            } else {
                format!(
                    "; shard {k}/{n}: {} is incomplete (continue it with --resume)",
                    given.join(", ")
                )
            });
        }
        if ks.len() > LISTED {
            msg.push_str(&format!("; and {} more shards", ks.len() - LISTED));
        }
    }
    if !torn.is_empty() {
        let names: Vec<String> = torn
            .iter()
            .map(|&f| parts[f].display().to_string())
            .collect();
        msg.push_str(&format!(
            "; {} ended in a torn line (a run killed while writing)",
            names.join(", ")
        ));
    }
    msg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_compressed() {
        assert_eq!(ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
        let many: Vec<usize> = (0..40).map(|i| i * 2).collect();
        assert!(
            ranges(&many).ends_with("… (28 more ranges)"),
            "{}",
            ranges(&many)
        );
    }
}
