//! The header every `report.json` starts with: which tool wrote it, which version, on how many
//! threads, from which command line and with which seed, so that a report says how to make it
//! again.

use serde::Serialize;

/// The shared first fields of every report (flattened into it with `#[serde(flatten)]`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RunHeader {
    /// The command that wrote the report, as a user types it (`"clip nlos"`).
    pub tool: String,
    /// The version of clip that wrote it.
    pub version: String,
    /// Worker threads (rayon's pool) the run had.
    pub threads: usize,
    /// The process's command line, argument by argument (non-UTF-8 bytes replaced).
    pub command_line: Vec<String>,
    /// The seed of every random draw of the run; `null` where nothing random was drawn.
    pub seed: Option<u64>,
}

impl RunHeader {
    /// The header for `tool` in this process: the crate's version, rayon's current thread
    /// count, this process's arguments and no seed.
    pub fn new(tool: impl Into<String>) -> Self {
        RunHeader {
            tool: tool.into(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            threads: rayon::current_num_threads(),
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
            seed: None,
        }
    }

    /// The same header with the run's seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_serialises_the_five_fields_in_order() {
        let h = RunHeader::new("clip test").with_seed(7);
        let json = serde_json::to_string(&h).unwrap();
        let keys: Vec<usize> = [
            "\"tool\"",
            "\"version\"",
            "\"threads\"",
            "\"command_line\"",
            "\"seed\":7",
        ]
        .iter()
        .map(|k| {
            json.find(k)
                .unwrap_or_else(|| panic!("{k} missing from {json}"))
        })
        .collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]), "{json}");
        assert!(h.threads >= 1);
        assert!(!h.command_line.is_empty());
    }
}
