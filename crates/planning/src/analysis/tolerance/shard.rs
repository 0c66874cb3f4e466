//! `--shard K/N`: the K-th of N contiguous blocks of cases, so that the shards' rows, concatenated
//! in order, are the rows of the whole run.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// The whole run as one shard.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// The case ids of this shard among `cases`: [⌊(K−1)·C/N⌋, ⌊K·C/N⌋).
    pub fn cases(&self, cases: usize) -> Range<usize> {
        let at = |k: u64| (k as u128 * cases as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("--shard {s}: {why}");
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 2/8"))?;
        let parse = |v: &str, name: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|_| bad(&format!("{name} is not a whole number")))
        };
        let (index, count) = (parse(k, "K")?, parse(n, "N")?);
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(bad(&format!("K must be between 1 and N = {count}")));
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_cases_in_order() {
        for cases in [0, 1, 5, 7, 100, 1001] {
            for count in 1..=9 {
                let mut next = 0;
                for index in 1..=count {
                    let r = Shard { index, count }.cases(cases);
                    assert_eq!(r.start, next);
                    assert!(r.len() <= cases / count as usize + 1);
                    next = r.end;
                }
                assert_eq!(next, cases);
            }
        }
    }

    #[test]
    fn bad_shards_are_refused_with_the_reason() {
        assert_eq!("2/3".parse(), Ok(Shard { index: 2, count: 3 }));
        for (s, why) in [
            ("0/3", "between 1 and N = 3"),
            ("4/3", "between 1 and N = 3"),
            ("1/0", "at least 1"),
            ("3", "expected K/N"),
            ("a/3", "K is not"),
            ("-1/3", "K is not"),
        ] {
            let e = s.parse::<Shard>().unwrap_err();
            assert!(e.contains(why) && e.contains(s), "{s}: {e}");
        }
    }
}
