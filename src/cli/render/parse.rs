//! `render`'s option values: sizes, byte counts, times, rates and angles, each refused
//! with an example of what it expects.

/// A finite time in seconds.
pub fn parse_seconds(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(seconds) if seconds.is_finite() => Ok(seconds),
        _ => Err(format!("\"{text}\" is not a time in seconds such as 0.4")),
    }
}

/// A frame rate in (0, 1000].
pub fn parse_fps(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(fps) if fps > 0.0 && fps <= 1000.0 => Ok(fps),
        _ => Err(format!(
            "\"{text}\" is not a frame rate: a number of frames a second above 0 and at most 1000, such as 24"
        )),
    }
}

/// `WIDTHxHEIGHT` → (width, height); the planner checks the device's limits.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("\"{text}\" is not WIDTHxHEIGHT, e.g. 512x512"))?;
    let parse = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| {
            format!("\"{text}\" is not WIDTHxHEIGHT with whole positive numbers, e.g. 512x512")
        })
    };
    let size = (parse(w)?, parse(h)?);
    if size.0 == 0 || size.1 == 0 {
        return Err(format!(
            "impossible image size \"{text}\": width and height must be at least 1"
        ));
    }
    Ok(size)
}

/// A finite angle in degrees.
pub fn parse_degrees(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(degrees) if degrees.is_finite() => Ok(degrees),
        _ => Err(format!(
            "\"{text}\" is not an angle in degrees such as 360 or -90"
        )),
    }
}

/// `4G`, `512M`, `64K`, `1.5GiB` or a plain byte count → bytes.
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let digits = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(digits);
    let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("\"{text}\" is not a size such as 512M or 4G")),
    };
    match number.parse::<f64>() {
        Ok(n) if n.is_finite() && n > 0.0 => Ok((n * scale as f64) as u64),
        _ => Err(format!("\"{text}\" is not a size such as 512M or 4G")),
    }
}
