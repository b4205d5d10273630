//! Quantities as messages show them.

/// Bytes in the unit that fits, as a budget is read: `512 bytes`, `4.00 KiB`,
/// `95.37 MiB`, `2.00 GiB` (a budget of one byte once read "0.00 GiB").
pub fn byte_size(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if bytes < 1024 {
        return format!("{bytes} byte{}", if bytes == 1 { "" } else { "s" });
    }
    let mut value = bytes as f64 / 1024.0;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    format!("{value:.2} {}", UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_counts_read_in_the_unit_that_fits() {
        assert_eq!(byte_size(1), "1 byte");
        assert_eq!(byte_size(1023), "1023 bytes");
        assert_eq!(byte_size(64 << 10), "64.00 KiB");
        assert_eq!(byte_size(3 << 29), "1.50 GiB");
    }
}
