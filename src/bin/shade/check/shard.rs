//! `--shard K/N`: a deterministic share of the scenes, chosen by a hash of each scene's name, so
//! that N CI jobs together check every scene exactly once whatever order the files are listed in.

use std::str::FromStr;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("`{s}`: a shard is K/N with 1 <= K <= N, e.g. 2/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// Whether the scene `name` belongs to this shard.
    pub fn holds(self, name: &str) -> bool {
        fnv1a(name.as_bytes()) % u64::from(self.count) == u64::from(self.index - 1)
    }
}

/// 64-bit FNV-1a: stable across platforms, versions and runs (unlike `std`'s hasher).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        assert_eq!("2/4".parse(), Ok(Shard { index: 2, count: 4 }));
        for bad in ["0/4", "5/4", "2", "a/b", "1/0", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_cover_every_name_once_and_are_balanced() {
        let names: Vec<String> = (0..4000).map(|i| format!("scene-{i:04}")).collect();
        for n in [1, 2, 3, 7] {
            let mut sizes = vec![0usize; n as usize];
            for name in &names {
                let holders: Vec<u32> = (1..=n)
                    .filter(|&k| Shard { index: k, count: n }.holds(name))
                    .collect();
                assert_eq!(holders.len(), 1, "{name} in {holders:?} of {n}");
                sizes[holders[0] as usize - 1] += 1;
            }
            let mean = names.len() as f64 / f64::from(n);
            for s in sizes {
                assert!(
                    (s as f64 - mean).abs() < 0.1 * mean,
                    "{n} shards: {s} vs {mean}"
                );
            }
        }
        // Stable: FNV-1a's published test vectors, so a name never moves between releases.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
