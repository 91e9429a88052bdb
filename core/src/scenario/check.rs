//! The value checks of scenario keys: each returns the message of a
//! [`super::ScenarioError`] ("x is out of range: allowed (lo, hi]"), never panics.

/// A number as a message shows it: plain for everyday magnitudes, `1e-300` otherwise
/// (Rust's `{}` writes every digit of 1e-300).
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// One end of an allowed range; `named` ends print the key they come from.
#[derive(Debug, Clone, Copy)]
pub enum Bound {
    Open(f64, Option<&'static str>),
    Closed(f64, Option<&'static str>),
}

pub fn open(v: f64) -> Bound {
    Bound::Open(v, None)
}

pub fn closed(v: f64) -> Bound {
    Bound::Closed(v, None)
}

/// An open end that is the value of another key (`below(sensing_zone, "ugv.sensing_zone")`).
pub fn open_key(v: f64, key: &'static str) -> Bound {
    Bound::Open(v, Some(key))
}

impl Bound {
    fn value(self) -> f64 {
        match self {
            Bound::Open(v, _) | Bound::Closed(v, _) => v,
        }
    }

    fn text(self) -> String {
        match self {
            Bound::Open(v, Some(k)) | Bound::Closed(v, Some(k)) => format!("{k} = {}", num(v)),
            Bound::Open(v, None) | Bound::Closed(v, None) => num(v),
        }
    }

    fn is_open(self) -> bool {
        matches!(self, Bound::Open(..))
    }
}

/// A check of one key's value.
pub trait Check<T> {
    fn check(&self, v: &T) -> Result<(), String>;
}

/// No constraint beyond the type.
pub struct Any;

pub fn any() -> Any {
    Any
}

impl<T> Check<T> for Any {
    fn check(&self, _: &T) -> Result<(), String> {
        Ok(())
    }
}

/// A real range `(lo, hi]` etc.; NaN is always out of range.
pub struct Range(pub Bound, pub Bound);

pub fn range(lo: Bound, hi: Bound) -> Range {
    Range(lo, hi)
}

impl Check<f64> for Range {
    fn check(&self, v: &f64) -> Result<(), String> {
        let (lo, hi) = (self.0, self.1);
        let above = if lo.is_open() { *v > lo.value() } else { *v >= lo.value() };
        let below = if hi.is_open() { *v < hi.value() } else { *v <= hi.value() };
        if above && below {
            return Ok(());
        }
        let l = if lo.is_open() { "(" } else { "[" };
        let h = if hi.is_open() { ")" } else { "]" };
        Err(format!("{} is out of range: allowed {l}{}, {}{h}", num(*v), lo.text(), hi.text()))
    }
}

/// An integer range `[lo, hi]`.
pub struct Int(pub u64, pub u64);

pub fn int(lo: u64, hi: u64) -> Int {
    Int(lo, hi)
}

impl<T: Copy + Into<u64> + std::fmt::Display> Check<T> for Int {
    fn check(&self, v: &T) -> Result<(), String> {
        if (self.0..=self.1).contains(&(*v).into()) {
            Ok(())
        } else {
            Err(format!("{v} is out of range: allowed [{}, {}]", self.0, self.1))
        }
    }
}

/// The check of an optional key, applied when it is present.
pub struct Opt<C>(pub C);

pub fn opt<C>(c: C) -> Opt<C> {
    Opt(c)
}

impl<T, C: Check<T>> Check<Option<T>> for Opt<C> {
    fn check(&self, v: &Option<T>) -> Result<(), String> {
        v.as_ref().map_or(Ok(()), |v| self.0.check(v))
    }
}

/// A box `[lo, hi]` with `lo < hi`, both finite and within `max`.
pub struct Interval(pub f64);

pub fn interval(max: f64) -> Interval {
    Interval(max)
}

impl Check<[f64; 2]> for Interval {
    fn check(&self, b: &[f64; 2]) -> Result<(), String> {
        let m = self.0;
        if b[0].is_finite() && b[1].is_finite() && b[0] < b[1] && b[0].abs() <= m && b[1].abs() <= m {
            Ok(())
        } else {
            Err(format!("{b:?}: allowed [lo, hi] with lo < hi, |value| <= {m}"))
        }
    }
}

/// A point `[x, y]`, both finite and within `max`.
pub struct Point(pub f64);

pub fn point(max: f64) -> Point {
    Point(max)
}

impl Check<[f64; 2]> for Point {
    fn check(&self, p: &[f64; 2]) -> Result<(), String> {
        let m = self.0;
        if p.iter().all(|v| v.is_finite() && v.abs() <= m) {
            Ok(())
        } else {
            Err(format!("{p:?}: allowed [x, y] with |value| <= {}", num(m)))
        }
    }
}

/// A size `[width, height]`, both in `(0, max]`.
pub struct Size(pub f64);

pub fn size(max: f64) -> Size {
    Size(max)
}

impl Check<[f64; 2]> for Size {
    fn check(&self, s: &[f64; 2]) -> Result<(), String> {
        let m = self.0;
        if s.iter().all(|v| *v > 0.0 && *v <= m) {
            Ok(())
        } else {
            Err(format!("{s:?}: allowed [width, height], each in (0, {}]", num(m)))
        }
    }
}

/// Any custom rule: a closure returning the message.
pub struct Rule<F>(pub F);

pub fn rule<T, F: Fn(&T) -> Result<(), String>>(f: F) -> Rule<F> {
    Rule(f)
}

impl<T, F: Fn(&T) -> Result<(), String>> Check<T> for Rule<F> {
    fn check(&self, v: &T) -> Result<(), String> {
        (self.0)(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_name_their_ends_and_reject_nan() {
        let r = range(open(0.0), closed(1.0));
        assert!(r.check(&0.5).is_ok() && r.check(&1.0).is_ok());
        assert_eq!(r.check(&0.0).unwrap_err(), "0 is out of range: allowed (0, 1]");
        assert!(r.check(&f64::NAN).is_err());
        let k = range(open(0.0), open_key(200.0, "ugv.sensing_zone"));
        assert_eq!(k.check(&300.0).unwrap_err(), "300 is out of range: allowed (0, ugv.sensing_zone = 200)");
        assert!(int(1, 4).check(&5u32).is_err() && int(1, 4).check(&4u32).is_ok());
        assert!(opt(int(1, 4)).check(&None::<u32>).is_ok());
        assert!(interval(10.0).check(&[2.0, 1.0]).is_err());
    }
}
