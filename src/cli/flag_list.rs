//! Comma-separated list flags (`--seeds 11,13,15`, `--densities`): one parser, one error line.

/// Parses a comma-separated list (`11,13,15`); empty items are skipped, so `""` is empty.
pub fn parse_list<T: std::str::FromStr>(flag: &str, text: &str) -> anyhow::Result<Vec<T>> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<T>().map_err(|_| {
                anyhow::anyhow!(
                    "{flag}: '{s}' is not a non-negative integer; write e.g. {flag} 11,13,15"
                )
            })
        })
        .collect()
}
