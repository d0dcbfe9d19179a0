//! Arithmetic on one input or on [`LANES`] inputs at once, so that one kernel serves both.
//!
//! The closed-form kernels ([`crate::kinematics::dyads`]) are written once over a [`Real`]: `f64` for the
//! step-by-step sweep, [`F64s`] (an array of `LANES` values, each operation element by element)
//! for the batch evaluation of many inputs, which the compiler turns into packed SIMD
//! instructions. Every operation is the same IEEE operation in the same order in both, so the
//! two give bit-identical results; branches become masks ([`Real::select`]).

use std::ops::{Add, Mul, Neg, Sub};

/// Inputs evaluated together by the batch kernels.
pub const LANES: usize = 4;

/// A real number, or `LANES` of them.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// Per lane: a condition.
    type Mask: Copy;
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    /// num / self.
    fn divide(num: f64, den: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
    fn abs(self) -> Self;
    /// The power of two 2^-e that scales a value m 2^e (m in [1, 2)) into [1, 2); 1 where the
    /// value is zero, subnormal, of the largest binade or not finite (exact: bits only).
    fn binade_scale(self) -> Self;
    /// self > other.
    fn greater(self, other: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether the condition holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// self >= 0 and other > 0.
    fn nonnegative_and_positive(self, other: Self) -> Self::Mask;
    /// self != 0.
    fn nonzero(self) -> Self::Mask;
    /// a where the mask holds, else b.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether a kernel should stop on this mask: a single input stops where it fails; lanes
    /// go on (a failed lane is marked instead, and its values are not used).
    fn stop(mask: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn divide(num: f64, den: f64) -> f64 {
        num / den
    }
    #[inline(always)]
    fn min(self, other: f64) -> f64 {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn binade_scale(self) -> f64 {
        let e = (self.to_bits() >> 52) & 0x7ff;
        if e == 0 || e >= 0x7fe {
            1.0
        } else {
            f64::from_bits((0x7fe - e) << 52)
        }
    }
    #[inline(always)]
    fn greater(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn nonnegative_and_positive(self, other: f64) -> bool {
        self >= 0.0 && other > 0.0
    }
    #[inline(always)]
    fn nonzero(self) -> bool {
        self != 0.0
    }
    #[inline(always)]
    fn select(mask: bool, a: f64, b: f64) -> f64 {
        if mask {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn stop(mask: bool) -> bool {
        !mask
    }
}

/// `LANES` reals, every operation element by element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F64s(pub [f64; LANES]);

impl F64s {
    #[inline(always)]
    pub(crate) fn map(self, f: impl Fn(f64) -> f64) -> F64s {
        F64s(std::array::from_fn(|i| f(self.0[i])))
    }
    #[inline(always)]
    fn zip(self, o: F64s, f: impl Fn(f64, f64) -> f64) -> F64s {
        F64s(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
}

impl Add for F64s {
    type Output = F64s;
    #[inline(always)]
    fn add(self, o: F64s) -> F64s {
        self.zip(o, |a, b| a + b)
    }
}

impl Sub for F64s {
    type Output = F64s;
    #[inline(always)]
    fn sub(self, o: F64s) -> F64s {
        self.zip(o, |a, b| a - b)
    }
}

impl Mul for F64s {
    type Output = F64s;
    #[inline(always)]
    fn mul(self, o: F64s) -> F64s {
        self.zip(o, |a, b| a * b)
    }
}

impl Neg for F64s {
    type Output = F64s;
    #[inline(always)]
    fn neg(self) -> F64s {
        self.map(|a| -a)
    }
}

impl Real for F64s {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn splat(v: f64) -> F64s {
        F64s([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> F64s {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn divide(num: f64, den: F64s) -> F64s {
        den.map(|d| num / d)
    }
    #[inline(always)]
    fn min(self, other: F64s) -> F64s {
        self.zip(other, f64::min)
    }
    #[inline(always)]
    fn max(self, other: F64s) -> F64s {
        self.zip(other, f64::max)
    }
    #[inline(always)]
    fn abs(self) -> F64s {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn binade_scale(self) -> F64s {
        self.map(<f64 as Real>::binade_scale)
    }
    #[inline(always)]
    fn greater(self, other: F64s) -> [bool; LANES] {
        std::array::from_fn(|i| self.0[i] > other.0[i])
    }
    #[inline(always)]
    fn and(a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        std::array::from_fn(|i| a[i] && b[i])
    }
    #[inline(always)]
    fn all(mask: [bool; LANES]) -> bool {
        mask.iter().all(|&m| m)
    }
    #[inline(always)]
    fn nonnegative_and_positive(self, other: F64s) -> [bool; LANES] {
        std::array::from_fn(|i| self.0[i] >= 0.0 && other.0[i] > 0.0)
    }
    #[inline(always)]
    fn nonzero(self) -> [bool; LANES] {
        std::array::from_fn(|i| self.0[i] != 0.0)
    }
    #[inline(always)]
    fn select(mask: [bool; LANES], a: F64s, b: F64s) -> F64s {
        F64s(std::array::from_fn(
            |i| if mask[i] { a.0[i] } else { b.0[i] },
        ))
    }
    #[inline(always)]
    fn stop(_: [bool; LANES]) -> bool {
        false
    }
}

/// A planar vector over a [`Real`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V2<S> {
    pub x: S,
    pub y: S,
}

impl<S: Real> V2<S> {
    #[inline(always)]
    pub fn new(x: S, y: S) -> V2<S> {
        V2 { x, y }
    }
    #[inline(always)]
    pub fn splat(v: [f64; 2]) -> V2<S> {
        V2::new(S::splat(v[0]), S::splat(v[1]))
    }
    #[inline(always)]
    pub fn dot(self, o: V2<S>) -> S {
        self.x * o.x + self.y * o.y
    }
    #[inline(always)]
    pub fn norm_squared(self) -> S {
        self.dot(self)
    }
    /// J v: rotated by +90 degrees.
    #[inline(always)]
    pub fn perp(self) -> V2<S> {
        V2::new(-self.y, self.x)
    }
    #[inline(always)]
    pub fn scale(self, s: S) -> V2<S> {
        V2::new(self.x * s, self.y * s)
    }
}

impl<S: Real> Add for V2<S> {
    type Output = V2<S>;
    #[inline(always)]
    fn add(self, o: V2<S>) -> V2<S> {
        V2::new(self.x + o.x, self.y + o.y)
    }
}

impl<S: Real> Sub for V2<S> {
    type Output = V2<S>;
    #[inline(always)]
    fn sub(self, o: V2<S>) -> V2<S> {
        V2::new(self.x - o.x, self.y - o.y)
    }
}

/// A homogeneous planar point or line over a [`Real`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<S> {
    pub x: S,
    pub y: S,
    pub z: S,
}

impl<S: Real> V3<S> {
    #[inline(always)]
    pub fn new(x: S, y: S, z: S) -> V3<S> {
        V3 { x, y, z }
    }
    /// a x b: the line through two points, or the meeting point of two lines.
    #[inline(always)]
    pub fn cross(self, b: V3<S>) -> V3<S> {
        V3::new(
            self.y * b.z - self.z * b.y,
            self.z * b.x - self.x * b.z,
            self.x * b.y - self.y * b.x,
        )
    }
    /// (x^2 + y^2) + z^2.
    #[inline(always)]
    pub fn norm_squared(self) -> S {
        self.x * self.x + self.y * self.y + self.z * self.z
    }
    #[inline(always)]
    pub fn scale(self, s: S) -> V3<S> {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
    /// The largest absolute component.
    #[inline(always)]
    pub fn max_abs(self) -> S {
        self.x.abs().max(self.y.abs()).max(self.z.abs())
    }
}

/// Where a kernel reads and writes points: a pose stored as pairs (one input) or a block of
/// `LANES` poses, one [`V2<F64s>`] per point.
pub trait Points<S> {
    fn get(&self, i: usize) -> V2<S>;
    fn set(&mut self, i: usize, v: V2<S>);
}

impl Points<f64> for [[f64; 2]] {
    #[inline(always)]
    fn get(&self, i: usize) -> V2<f64> {
        let [x, y] = self[i];
        V2::new(x, y)
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: V2<f64>) {
        self[i] = [v.x, v.y];
    }
}

impl Points<F64s> for [V2<F64s>] {
    #[inline(always)]
    fn get(&self, i: usize) -> V2<F64s> {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: V2<F64s>) {
        self[i] = v;
    }
}
