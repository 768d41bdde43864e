//! A particle system's look: colour and drawn size over a particle's age, as keyframes interpolated
//! linearly (and held constant before the first and after the last). Views read it; the dynamics never do.

use crate::Error;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Parses `#rrggbb` (hex digits, either case).
    pub fn parse(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#')?;
        if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Rgb(c(0)?, c(2)?, c(4)?))
    }

    fn mix(self, other: Rgb, s: f64) -> Rgb {
        let m = |a: u8, b: u8| (f64::from(a) + s * (f64::from(b) - f64::from(a))).round() as u8;
        Rgb(m(self.0, other.0), m(self.1, other.1), m(self.2, other.2))
    }
}

/// One keyframe: at `age`, this colour and size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisualKey {
    /// Age \[s\] ≥ 0.
    pub age: f64,
    /// Colour.
    pub color: Rgb,
    /// Drawn radius \[m\]; `None` (in every key alike): the particle's own radius.
    pub size: Option<f64>,
}

/// Colour and size over age.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualMaterial {
    keys: Vec<VisualKey>,
}

impl VisualMaterial {
    /// A constant look.
    pub fn constant(color: Rgb, size: Option<f64>) -> Self {
        Self {
            keys: vec![VisualKey {
                age: 0.0,
                color,
                size,
            }],
        }
    }

    /// Validated keyframes: at least one, ages finite, ≥ 0 and strictly increasing, sizes finite and ≥ 0
    /// and given in every key or in none. `path` names the keys in errors (`….keys`).
    pub fn new(keys: Vec<VisualKey>, path: &str) -> Result<Self, Error> {
        if keys.is_empty() {
            return Err(Error::invalid(path, "needs at least one keyframe"));
        }
        for (i, k) in keys.iter().enumerate() {
            if !(k.age.is_finite() && k.age >= 0.0) {
                return Err(Error::invalid(
                    format!("{path}[{i}].age"),
                    format!("must be a finite age ≥ 0 in seconds, got {}", k.age),
                ));
            }
            if i > 0 && k.age <= keys[i - 1].age {
                return Err(Error::invalid(
                    format!("{path}[{i}].age"),
                    format!(
                        "must exceed the previous keyframe's age {}, got {}",
                        keys[i - 1].age,
                        k.age
                    ),
                ));
            }
            match k.size {
                Some(s) if !(s.is_finite() && s >= 0.0) => {
                    return Err(Error::invalid(
                        format!("{path}[{i}].size"),
                        format!("must be a finite radius ≥ 0 in metres, got {s}"),
                    ));
                }
                _ => {}
            }
            if k.size.is_some() != keys[0].size.is_some() {
                return Err(Error::invalid(
                    format!("{path}[{i}].size"),
                    "give a size in every keyframe or in none (none: the particle's radius)",
                ));
            }
        }
        Ok(Self { keys })
    }

    /// The keyframes.
    pub fn keys(&self) -> &[VisualKey] {
        &self.keys
    }

    /// Colour and drawn radius \[m\] at `age` for a particle of radius `radius` (used when the keys give no
    /// size).
    pub fn at(&self, age: f64, radius: f64) -> (Rgb, f64) {
        let k = &self.keys;
        let size = |key: &VisualKey| key.size.unwrap_or(radius);
        let j = k.partition_point(|key| key.age <= age);
        if j == 0 {
            return (k[0].color, size(&k[0]));
        }
        if j == k.len() {
            let last = &k[k.len() - 1];
            return (last.color, size(last));
        }
        let (a, b) = (&k[j - 1], &k[j]);
        let s = (age - a.age) / (b.age - a.age);
        (a.color.mix(b.color, s), size(a) + s * (size(b) - size(a)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(age: f64, c: &str, size: Option<f64>) -> VisualKey {
        VisualKey {
            age,
            color: Rgb::parse(c).unwrap(),
            size,
        }
    }

    #[test]
    fn parse_colours() {
        assert_eq!(Rgb::parse("#ff8000"), Some(Rgb(255, 128, 0)));
        assert_eq!(Rgb::parse("#FFfFfF"), Some(Rgb(255, 255, 255)));
        for bad in ["ff8000", "#ff800", "#ff80000", "#gg0000", "#ff80é"] {
            assert_eq!(Rgb::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn interpolates_between_keys_and_holds_outside() {
        let m = VisualMaterial::new(
            vec![
                key(0.5, "#000000", Some(0.0)),
                key(1.5, "#ff0064", Some(0.2)),
            ],
            "k",
        )
        .unwrap();
        assert_eq!(m.at(0.0, 9.0), (Rgb(0, 0, 0), 0.0));
        let (c, s) = m.at(1.0, 9.0);
        assert_eq!(c, Rgb(128, 0, 50));
        assert!((s - 0.1).abs() < 1e-15);
        assert_eq!(m.at(7.0, 9.0), (Rgb(255, 0, 100), 0.2));
        // Without sizes, the particle's radius.
        let r = VisualMaterial::new(vec![key(0.0, "#000000", None)], "k").unwrap();
        assert_eq!(r.at(3.0, 0.25).1, 0.25);
    }

    #[test]
    fn bad_keys_name_the_field() {
        let err = |keys| VisualMaterial::new(keys, "m.keys").unwrap_err().to_string();
        assert!(err(vec![]).starts_with("m.keys:"));
        let e = err(vec![key(1.0, "#000000", None), key(1.0, "#000000", None)]);
        assert!(e.starts_with("m.keys[1].age:"), "{e}");
        let e = err(vec![key(0.0, "#000000", Some(-1.0))]);
        assert!(e.starts_with("m.keys[0].size:"), "{e}");
        let e = err(vec![
            key(0.0, "#000000", Some(1.0)),
            key(1.0, "#000000", None),
        ]);
        assert!(e.starts_with("m.keys[1].size:"), "{e}");
    }
}
