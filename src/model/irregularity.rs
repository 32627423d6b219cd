//! Rail vertical irregularity `r(x)` and wheel flats: random profiles from the standard track
//! spectra, measured profiles read from CSV, isolated defects, and the geometry of a flat.
//!
//! This module only builds geometry. The vehicle model feeds it into the wheel-rail contact.
//!
//! # Sign and units
//! `r(x)` is in m and **positive downward**: a dip in the rail top is positive, a bump is
//! negative. That matches the crate's convention that vertical displacements are positive
//! downward, so the contact compression is `delta = w_wheel - w_rail - r(x_contact)` (the
//! wheel has to go down by `r` to stay in contact). `x` is in m along the track, from the
//! track's left end. Wheel flats ([`WheelFlat::gap`]) remove wheel material, so they enter
//! the contact exactly like `r`: `delta = w_wheel - w_rail - r(x) - g_flat(s)`.
//!
//! # Spectrum convention: read this before comparing with a paper
//! Every power spectral density (PSD) here is
//! - **one-sided**: defined for `Omega >= 0` only, so the variance is
//!   `sigma^2 = integral from 0 to infinity of S(Omega) dOmega`;
//! - **per angular wavenumber** `Omega = 2 pi / lambda` in rad/m, so `S` is in m^2/(rad/m);
//! - in **m^2**, even where the source tabulates cm^2 (the FRA tables).
//!
//! Factor-2 and factor-2-pi errors hide in the conversions. With `n = Omega / (2 pi)` in
//! cycle/m and `lambda = 1/n`:
//! - one-sided per cycle/m: `G(n) = 2 pi S(2 pi n)` ([`per_rad_to_per_cycle`]);
//! - two-sided per rad/m, for `-infinity < Omega < infinity`: `S2(Omega) = S(|Omega|) / 2`
//!   ([`one_sided_to_two_sided`]).
//!
//! The same variance results from each: `integral S dOmega = integral G dn =
//! integral over both signs of S2 dOmega`. The tests check that numerically.
//!
//! The sources quote the FRA and German spectra without always saying "one-sided". We read
//! them as one-sided per rad/m because the simulation codes that use them (see
//! [`Spectrum`]) generate profiles with cosine amplitudes `sqrt(2 S(Omega_k) dOmega)` over
//! `Omega > 0`, which is exactly the one-sided reading. A two-sided reading would give
//! RMS values larger by `sqrt(2)`.
//!
//! # Random profiles
//! [`RandomProfileSpec::generate`] superposes `N` cosines (the spectral representation
//! method of Shinozuka and Deodatis, 1991). The band `[Omega_min, Omega_max]`
//! (`Omega = 2 pi / lambda`) is cut into `N` equal bins. Bin `k` gives one cosine of
//! amplitude `a_k = sqrt(2 V_k)`, where `V_k` is the integral of `S` over the bin, at a random
//! wavenumber inside the bin, with a random phase:
//! `r(x) = sum_k a_k cos(Omega_k x + phi_k)`. Its mean square `sum a_k^2 / 2` is the variance
//! of the band, to quadrature accuracy. Placing each wavenumber at random in its bin, rather than
//! at the centre, keeps the profile from repeating with period `2 pi / dOmega`.
//!
//! The random numbers come from xoshiro256** seeded through SplitMix64 (Blackman and Vigna),
//! written out in this module. A seed gives the same profile for as long as this file is
//! unchanged, whatever version of any crate is used. It is bit-identical on one platform. Across
//! platforms the last bits may differ, because `f64::sin_cos` comes from the system maths library.
//!
//! The sum is evaluated once on a uniform grid, with its exact derivative, and read back by
//! cubic Hermite interpolation. At the default spacing `lambda_min / 10` the interpolation error
//! of the shortest wave is below 0.05 % of its amplitude, and the slope is continuous.
//!
//! # References
//! - Hamid, Rasmussen, Baluja & Yang, *Analytical descriptions of track geometry variations*,
//!   DOT/FRA/ORD-83/03.1, 1983: the FRA track-class spectra.
//! - Shinozuka & Deodatis, *Simulation of stochastic processes by spectral representation*,
//!   Appl. Mech. Rev. 44(4), 1991: the harmonic superposition.
//! - Jenkins, Stephenson, Clayton, Morland & Lyon, *The effect of track and vehicle parameters
//!   on wheel/rail vertical dynamic forces*, Railway Eng. J. 3, 1974: the dipped joint of total
//!   angle `2 alpha`.
//! - Blackman & Vigna, *Scrambled linear pseudorandom number generators*, ACM TOMS 47(4),
//!   2021: xoshiro256** and its SplitMix64 seeding.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use crate::units::{parse_quantity, Angle, Dim, Length};

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why an irregularity or wheel flat could not be built.
#[derive(Debug, thiserror::Error)]
pub enum IrregularityError {
    /// A parameter is outside its admissible range.
    #[error("{name} = {value} is not admissible: {requirement}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// Its value, in SI units.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// There is no such FRA track class.
    #[error("FRA track class {class} does not exist: the classes are 1 (worst) to 6 (best)")]
    FraClass {
        /// The class asked for.
        class: u8,
    },
    /// The wavelength band is empty or inverted.
    #[error(
        "wavelength band [{lambda_min_m} m, {lambda_max_m} m] is empty: \
         need 0 < lambda_min < lambda_max"
    )]
    Band {
        /// Shortest wavelength, m.
        lambda_min_m: f64,
        /// Longest wavelength, m.
        lambda_max_m: f64,
    },
    /// The grid cannot represent the shortest wavelength.
    #[error(
        "grid spacing {spacing_m} m is too coarse for the shortest wavelength {lambda_min_m} m: \
         at most lambda_min / 4 = {limit_m} m (lambda_min / 10 is the default)"
    )]
    GridTooCoarse {
        /// The spacing asked for, m.
        spacing_m: f64,
        /// Shortest wavelength of the band, m.
        lambda_min_m: f64,
        /// The coarsest spacing allowed, m.
        limit_m: f64,
    },
    /// The profile would be too large to hold.
    #[error(
        "a profile of {length_m} m at {spacing_m} m spacing needs {points} grid points, \
         more than the limit of {limit}"
    )]
    TooManyPoints {
        /// Profile length, m.
        length_m: f64,
        /// Grid spacing, m.
        spacing_m: f64,
        /// Points needed.
        points: f64,
        /// Points allowed.
        limit: usize,
    },
    /// A file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A measured-profile CSV file is malformed.
    #[error("{file}, line {line}: {problem}")]
    Csv {
        /// The file, or the name given to the text.
        file: String,
        /// Line number, from 1; for [`MeasuredProfile::from_points`], the point number.
        line: usize,
        /// What is wrong.
        problem: CsvProblem,
    },
}

/// What is wrong with one line of a measured-profile CSV file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CsvProblem {
    /// The file has no lines other than blank lines and comments.
    #[error("the file is empty: expected a header such as `x [m],r [mm]` and data rows")]
    Empty,
    /// The first line is data, not a header naming the units.
    #[error(
        "the first line must be a header naming the units, such as `x [m],r [mm]` or \
         `x_m,r_mm`; found numbers"
    )]
    NoHeader,
    /// The header does not have exactly two columns.
    #[error("the header must have 2 columns (position, irregularity), found {found}")]
    HeaderColumns {
        /// Columns found.
        found: usize,
    },
    /// A header column names no unit.
    #[error(
        "column {column} (`{name}`) names no unit: write it as `{name} [m]`, `{name} (mm)` \
         or `{name}_mm`"
    )]
    MissingUnit {
        /// Column number, from 1.
        column: usize,
        /// The column's heading.
        name: String,
    },
    /// A header column names something that is not a length unit.
    #[error("column {column}: `{unit}` is not a length unit (use m, mm, cm, um or km)")]
    UnknownUnit {
        /// Column number, from 1.
        column: usize,
        /// The unit as written.
        unit: String,
    },
    /// A data row does not have two fields.
    #[error("expected 2 values (position, irregularity), found {found}")]
    FieldCount {
        /// Fields found.
        found: usize,
    },
    /// A field is not a finite number.
    #[error("column {column}: `{text}` is not a finite number")]
    BadNumber {
        /// Column number, from 1.
        column: usize,
        /// The text.
        text: String,
    },
    /// Positions must increase strictly.
    #[error("position {x_m} m does not increase from the previous row's {previous_m} m")]
    NotIncreasing {
        /// The previous position, m.
        previous_m: f64,
        /// This position, m.
        x_m: f64,
    },
    /// Fewer than two data rows.
    #[error("need at least 2 data rows to interpolate, found {rows}")]
    TooFewRows {
        /// Data rows found.
        rows: usize,
    },
}

/// `value` if it is finite and positive, else an [`IrregularityError::InvalidParameter`].
fn positive(name: &'static str, value: f64) -> Result<f64, IrregularityError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(IrregularityError::InvalidParameter {
            name,
            value,
            requirement: "must be finite and > 0",
        })
    }
}

/// `value` if it is finite, else an [`IrregularityError::InvalidParameter`].
fn finite(name: &'static str, value: f64) -> Result<f64, IrregularityError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(IrregularityError::InvalidParameter {
            name,
            value,
            requirement: "must be finite",
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Spectrum conventions
// ---------------------------------------------------------------------------------------------

/// Angular wavenumber `Omega = 2 pi / lambda`, rad/m, of a wavelength `lambda` in m.
pub fn wavenumber(wavelength_m: f64) -> f64 {
    TAU / wavelength_m
}

/// Converts a one-sided PSD per rad/m, `S(Omega)` in m^2/(rad/m), into a one-sided PSD per
/// cycle/m at the same point, `G(n) = 2 pi S(Omega)` in m^2/(cycle/m), where
/// `n = Omega / (2 pi)`. Evaluate `S` at `Omega = 2 pi n` first.
pub fn per_rad_to_per_cycle(s_per_rad: f64) -> f64 {
    TAU * s_per_rad
}

/// The inverse of [`per_rad_to_per_cycle`]: `S(Omega) = G(n) / (2 pi)` at `Omega = 2 pi n`.
pub fn per_cycle_to_per_rad(g_per_cycle: f64) -> f64 {
    g_per_cycle / TAU
}

/// One-sided PSD (over `Omega >= 0`) to two-sided (over all `Omega`, even): halves it.
pub fn one_sided_to_two_sided(s_one_sided: f64) -> f64 {
    0.5 * s_one_sided
}

/// Two-sided PSD to one-sided: doubles it.
pub fn two_sided_to_one_sided(s_two_sided: f64) -> f64 {
    2.0 * s_two_sided
}

// ---------------------------------------------------------------------------------------------
// Spectra
// ---------------------------------------------------------------------------------------------

/// `k` of the FRA vertical-profile spectrum, dimensionless: 0.25, the value both codes cited at
/// [`FRA_A_V_CM2`] use with the class table.
pub const FRA_K: f64 = 0.25;

/// Critical wavenumber `Omega_c` of the FRA vertical-profile spectrum, rad/m, the same for
/// every class.
pub const FRA_OMEGA_C: f64 = 0.8245;

/// Roughness `A_v` of the FRA vertical-profile spectrum, cm^2 rad/m, for classes 1 to 6.
///
/// Source values, the same in both public codes that quote them:
/// `DanielCanteroNTNU/TTB-2D`, `A04_Options.m` ("FRA version 2", citing A. R. B. Berawi,
/// *Improving railway track maintenance using power spectral density*, PhD thesis,
/// University of Porto), and a separate MATLAB/Python vehicle-bridge code in the public
/// code index that gives them as `A_v * 1e-4` m^2 rad/m with `k = 0.25` and
/// `Omega_c = 0.8245`. They go back to Hamid et al. (1983), whose table this session could not
/// read.
pub const FRA_A_V_CM2: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];

/// `Omega_r` of the German vertical-profile spectra, rad/m (both levels).
pub const GERMAN_OMEGA_R: f64 = 0.0206;

/// `Omega_c` of the German vertical-profile spectra, rad/m (both levels).
pub const GERMAN_OMEGA_C: f64 = 0.8246;

/// `A_v` of the German low-interference vertical spectrum, m^2 rad/m.
pub const GERMAN_A_V_LOW: f64 = 4.032e-7;

/// `A_v` of the German high-interference vertical spectrum, m^2 rad/m.
pub const GERMAN_A_V_HIGH: f64 = 1.080e-6;

/// An FRA track class, 1 (worst, lowest speed) to 6 (best).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FraClass(u8);

impl FraClass {
    /// The class `class`, 1 to 6.
    pub fn new(class: u8) -> Result<FraClass, IrregularityError> {
        if (1..=6).contains(&class) {
            Ok(FraClass(class))
        } else {
            Err(IrregularityError::FraClass { class })
        }
    }

    /// The class number, 1 to 6.
    pub fn number(self) -> u8 {
        self.0
    }

    /// Roughness `A_v` of the vertical profile, cm^2 rad/m, as tabulated.
    pub fn a_v_cm2(self) -> f64 {
        FRA_A_V_CM2[usize::from(self.0 - 1)]
    }
}

/// Interference level of the German track spectra.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interference {
    /// Low interference: good track, high-speed lines.
    Low,
    /// High interference: poorer track.
    High,
}

/// The rational spectrum shape shared by the FRA and German vertical spectra:
/// `S(Omega) = A Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))`, one-sided, in
/// m^2/(rad/m), with `Omega` in rad/m.
///
/// For FRA, `A = k A_v` (A_v converted to m^2 rad/m) and `Omega_r = 0`. For the German spectra,
/// `A = A_v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RationalPsd {
    a: f64,
    omega_r: f64,
    omega_c: f64,
}

impl RationalPsd {
    /// A spectrum of this shape. `a` is in m^2 rad/m (> 0); `omega_r` in rad/m (>= 0); `omega_c`
    /// in rad/m (> `omega_r`).
    pub fn new(a: f64, omega_r: f64, omega_c: f64) -> Result<RationalPsd, IrregularityError> {
        positive("spectrum amplitude A", a)?;
        if !(omega_r.is_finite() && omega_r >= 0.0) {
            return Err(IrregularityError::InvalidParameter {
                name: "Omega_r",
                value: omega_r,
                requirement: "must be finite and >= 0",
            });
        }
        if !(omega_c.is_finite() && omega_c > omega_r) {
            return Err(IrregularityError::InvalidParameter {
                name: "Omega_c",
                value: omega_c,
                requirement: "must be finite and > Omega_r",
            });
        }
        Ok(RationalPsd {
            a,
            omega_r,
            omega_c,
        })
    }

    /// `A`, m^2 rad/m.
    pub fn a(&self) -> f64 {
        self.a
    }

    /// `Omega_r`, rad/m.
    pub fn omega_r(&self) -> f64 {
        self.omega_r
    }

    /// `Omega_c`, rad/m.
    pub fn omega_c(&self) -> f64 {
        self.omega_c
    }

    /// One-sided PSD `S(Omega)`, m^2/(rad/m), at `omega` rad/m (> 0).
    pub fn psd(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        self.a * self.omega_c * self.omega_c
            / ((w2 + self.omega_r * self.omega_r) * (w2 + self.omega_c * self.omega_c))
    }

    /// An antiderivative of [`RationalPsd::psd`], from partial fractions:
    /// `A Omega_c^2 / (Omega_c^2 - Omega_r^2) [atan(Omega/Omega_r)/Omega_r - atan(Omega/Omega_c)/Omega_c]`,
    /// and `A [-1/Omega - atan(Omega/Omega_c)/Omega_c]` when `Omega_r = 0`.
    fn antiderivative(&self, omega: f64) -> f64 {
        let (wr, wc) = (self.omega_r, self.omega_c);
        let tail = (omega / wc).atan() / wc;
        if wr == 0.0 {
            self.a * (-1.0 / omega - tail)
        } else {
            self.a * wc * wc / (wc * wc - wr * wr) * ((omega / wr).atan() / wr - tail)
        }
    }

    /// Variance in the band `omega_lo..omega_hi` rad/m (`0 < omega_lo <= omega_hi`), m^2: the
    /// integral of the one-sided PSD, in closed form.
    pub fn variance(&self, omega_lo: f64, omega_hi: f64) -> f64 {
        self.antiderivative(omega_hi) - self.antiderivative(omega_lo)
    }
}

/// A standard spectrum of the vertical track irregularity (longitudinal level). Each is
/// one-sided per rad/m, in m^2/(rad/m) (see the module docs).
///
/// **A Chinese spectrum is not provided.** The Chinese high-speed spectrum (TB/T 3352-2014) is
/// a piecewise power law `S(f) = A / f^k` whose coefficients and breakpoints are given only in
/// the standard. This session found neither the standard nor two independent sources that
/// agreed on all the coefficients and their units. Rather than ship unchecked numbers, it is
/// left out. Use [`Spectrum::Rational`] or a measured profile instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// FRA (US Federal Railroad Administration) vertical profile of a track class:
    /// `S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))` with `k` = [`FRA_K`],
    /// `Omega_c` = [`FRA_OMEGA_C`] and `A_v` from [`FRA_A_V_CM2`], which is tabulated in cm^2 rad/m
    /// and converted here to m^2 rad/m (times 1e-4). The codes that quote it use it from 1.524 m to
    /// 304.8 m (5 ft to 1000 ft).
    Fra(FraClass),
    /// German vertical-profile spectrum, low or high interference:
    /// `S(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))` with
    /// `Omega_r` = [`GERMAN_OMEGA_R`], `Omega_c` = [`GERMAN_OMEGA_C`], and `A_v` =
    /// [`GERMAN_A_V_LOW`] or [`GERMAN_A_V_HIGH`] in m^2 rad/m. Values as given in two public codes:
    /// `DanielCanteroNTNU/TTB-2D` `A04_Options.m` (low level, citing Guo, Xia, De Roeck & Liu,
    /// *Integral model for train-track-bridge interaction on the Sesia viaduct*, Comput. Struct.
    /// 112-113, 2012) and a separate public Python routine that gives both levels (and the
    /// alignment and cross-level spectra) with the same `Omega_r` and `Omega_c`. A third public
    /// script has the same values. One more public code in the index has other amplitudes (1.08e-7
    /// for low, 4.032e-7 for high) and `Omega_s = 0.438` where `Omega_c` belongs. We take that as a
    /// transcription error, since the other three agree.
    German(Interference),
    /// Any spectrum of the same rational shape, for scaled or site-specific fits.
    Rational(RationalPsd),
}

impl Spectrum {
    /// The spectrum written in the shared rational shape.
    pub fn rational(&self) -> RationalPsd {
        match *self {
            Spectrum::Fra(class) => RationalPsd {
                a: FRA_K * class.a_v_cm2() * 1e-4,
                omega_r: 0.0,
                omega_c: FRA_OMEGA_C,
            },
            Spectrum::German(level) => RationalPsd {
                a: match level {
                    Interference::Low => GERMAN_A_V_LOW,
                    Interference::High => GERMAN_A_V_HIGH,
                },
                omega_r: GERMAN_OMEGA_R,
                omega_c: GERMAN_OMEGA_C,
            },
            Spectrum::Rational(r) => r,
        }
    }

    /// One-sided PSD `S(Omega)`, m^2/(rad/m), at angular wavenumber `omega` rad/m (> 0).
    pub fn psd(&self, omega: f64) -> f64 {
        self.rational().psd(omega)
    }

    /// One-sided PSD per cycle/m, `G(n) = 2 pi S(2 pi n)`, m^2/(cycle/m), at `n` cycle/m (> 0).
    pub fn psd_per_cycle(&self, n: f64) -> f64 {
        per_rad_to_per_cycle(self.psd(TAU * n))
    }

    /// Variance of the irregularity in `band`, m^2 (closed form).
    pub fn variance(&self, band: &WavelengthBand) -> f64 {
        self.rational().variance(band.omega_min(), band.omega_max())
    }

    /// RMS of the irregularity in `band`, m.
    pub fn rms(&self, band: &WavelengthBand) -> f64 {
        self.variance(band).sqrt()
    }

    /// A short name for recordings and summaries.
    pub fn label(&self) -> String {
        match self {
            Spectrum::Fra(c) => format!("FRA class {} vertical profile", c.number()),
            Spectrum::German(Interference::Low) => "German low-interference vertical".into(),
            Spectrum::German(Interference::High) => "German high-interference vertical".into(),
            Spectrum::Rational(r) => format!(
                "rational PSD (A = {:e} m^2 rad/m, Omega_r = {} rad/m, Omega_c = {} rad/m)",
                r.a, r.omega_r, r.omega_c
            ),
        }
    }
}

/// A band of wavelengths `[lambda_min, lambda_max]`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WavelengthBand {
    lambda_min: f64,
    lambda_max: f64,
}

impl Default for WavelengthBand {
    /// 1 m to 120 m. Waves shorter than about 1 m are rail roughness and corrugation, not track
    /// geometry, so these spectra do not describe them. Waves longer than 120 m matter only to the
    /// car body at high speed, and a 100 m model track cannot hold even one of them. EN 13848's
    /// D1 to D3 bands together cover 3 m to 150 m.
    fn default() -> Self {
        WavelengthBand {
            lambda_min: 1.0,
            lambda_max: 120.0,
        }
    }
}

impl WavelengthBand {
    /// The band from `lambda_min` to `lambda_max` (`0 < lambda_min < lambda_max`).
    pub fn new(
        lambda_min: Length,
        lambda_max: Length,
    ) -> Result<WavelengthBand, IrregularityError> {
        let (lo, hi) = (lambda_min.value(), lambda_max.value());
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
            return Err(IrregularityError::Band {
                lambda_min_m: lo,
                lambda_max_m: hi,
            });
        }
        Ok(WavelengthBand {
            lambda_min: lo,
            lambda_max: hi,
        })
    }

    /// Shortest wavelength, m.
    pub fn lambda_min(&self) -> f64 {
        self.lambda_min
    }

    /// Longest wavelength, m.
    pub fn lambda_max(&self) -> f64 {
        self.lambda_max
    }

    /// Lowest angular wavenumber `2 pi / lambda_max`, rad/m.
    pub fn omega_min(&self) -> f64 {
        wavenumber(self.lambda_max)
    }

    /// Highest angular wavenumber `2 pi / lambda_min`, rad/m.
    pub fn omega_max(&self) -> f64 {
        wavenumber(self.lambda_min)
    }
}

// ---------------------------------------------------------------------------------------------
// Random numbers: SplitMix64 -> xoshiro256**, written out so a seed means the same forever.
// ---------------------------------------------------------------------------------------------

/// SplitMix64 (Steele, Lea & Flood 2014), used only to expand a seed into xoshiro state.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// xoshiro256** 1.0 (Blackman & Vigna).
struct Xoshiro256StarStar([u64; 4]);

impl Xoshiro256StarStar {
    /// State from four SplitMix64 outputs of `seed`, as the authors recommend (never all zero).
    fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64(seed);
        Xoshiro256StarStar([sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()])
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.0;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)` from the top 53 bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

// ---------------------------------------------------------------------------------------------
// Random profile
// ---------------------------------------------------------------------------------------------

/// One cosine of a random profile: `amplitude cos(wavenumber x + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Amplitude, m.
    pub amplitude: f64,
    /// Angular wavenumber, rad/m.
    pub wavenumber: f64,
    /// Phase, rad, in `[0, 2 pi)`.
    pub phase: f64,
}

/// Largest grid a random profile may have (2 x 8 bytes per point: 320 MB).
pub const MAX_GRID_POINTS: usize = 20_000_000;

/// Default number of cosines. With the default band each bin is 3.0e-3 rad/m wide. A spectral
/// estimate over 1 km segments has a resolution of 6.3e-3 rad/m, so it sees about two cosines
/// per bin.
pub const DEFAULT_COMPONENTS: usize = 2048;

/// What random profile to generate: spectrum, band, seed and grid.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomProfileSpec {
    spectrum: Spectrum,
    band: WavelengthBand,
    components: usize,
    seed: u64,
    start: f64,
    length: f64,
    spacing: Option<f64>,
}

impl RandomProfileSpec {
    /// A profile of `spectrum` from `seed`, covering `start .. start + length` along the track,
    /// with the default band ([`WavelengthBand::default`]), [`DEFAULT_COMPONENTS`] cosines and
    /// grid spacing `lambda_min / 10`.
    pub fn new(spectrum: Spectrum, seed: u64, start: Length, length: Length) -> Self {
        RandomProfileSpec {
            spectrum,
            band: WavelengthBand::default(),
            components: DEFAULT_COMPONENTS,
            seed,
            start: start.value(),
            length: length.value(),
            spacing: None,
        }
    }

    /// With another wavelength band.
    pub fn with_band(mut self, band: WavelengthBand) -> Self {
        self.band = band;
        self
    }

    /// With `n` cosines (1 to 1,000,000).
    pub fn with_components(mut self, n: usize) -> Self {
        self.components = n;
        self
    }

    /// With grid spacing `dx` (at most `lambda_min / 4`).
    pub fn with_spacing(mut self, dx: Length) -> Self {
        self.spacing = Some(dx.value());
        self
    }

    /// The spectrum.
    pub fn spectrum(&self) -> &Spectrum {
        &self.spectrum
    }

    /// The band.
    pub fn band(&self) -> &WavelengthBand {
        &self.band
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Grid spacing that will be used, m.
    pub fn spacing(&self) -> f64 {
        self.spacing.unwrap_or(self.band.lambda_min / 10.0)
    }

    /// Draws the cosines and evaluates them on the grid.
    pub fn generate(&self) -> Result<RandomProfile, IrregularityError> {
        let start = finite("profile start", self.start)?;
        let length = positive("profile length", self.length)?;
        let dx = positive("grid spacing", self.spacing())?;
        let limit = self.band.lambda_min / 4.0;
        if dx > limit {
            return Err(IrregularityError::GridTooCoarse {
                spacing_m: dx,
                lambda_min_m: self.band.lambda_min,
                limit_m: limit,
            });
        }
        if !(1..=1_000_000).contains(&self.components) {
            return Err(IrregularityError::InvalidParameter {
                name: "number of cosines",
                value: self.components as f64,
                requirement: "must be 1 to 1,000,000",
            });
        }
        let points = (length / dx).ceil() + 1.0;
        if points > MAX_GRID_POINTS as f64 {
            return Err(IrregularityError::TooManyPoints {
                length_m: length,
                spacing_m: dx,
                points,
                limit: MAX_GRID_POINTS,
            });
        }
        let points = points as usize;

        let harmonics = self.harmonics();
        let (r, dr) = evaluate_on_grid(&harmonics, start, dx, points);
        Ok(RandomProfile {
            spec: self.clone(),
            harmonics,
            grid: HermiteGrid {
                x0: start,
                dx,
                r,
                dr,
            },
        })
    }

    /// The cosines: per bin, first the wavenumber's place in the bin, then the phase, both drawn
    /// from the seeded generator. The order is part of the seed's meaning: do not change it.
    fn harmonics(&self) -> Vec<Harmonic> {
        let psd = self.spectrum.rational();
        let (w_lo, w_hi) = (self.band.omega_min(), self.band.omega_max());
        let n = self.components;
        let d_omega = (w_hi - w_lo) / n as f64;
        let mut rng = Xoshiro256StarStar::seed_from_u64(self.seed);
        (0..n)
            .map(|k| {
                let a = w_lo + k as f64 * d_omega;
                let b = if k + 1 == n {
                    w_hi
                } else {
                    w_lo + (k + 1) as f64 * d_omega
                };
                let variance = gauss_legendre_5(|w| psd.psd(w), a, b);
                let wavenumber = a + rng.next_f64() * (b - a);
                let phase = TAU * rng.next_f64();
                Harmonic {
                    amplitude: (2.0 * variance).sqrt(),
                    wavenumber,
                    phase,
                }
            })
            .collect()
    }
}

/// Five-point Gauss-Legendre integral of `f` over `[a, b]`. Over one bin the PSD is smooth and
/// nearly polynomial, so this is exact to about 1e-12 relative.
fn gauss_legendre_5(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * X
        .iter()
        .zip(W)
        .map(|(x, w)| w * f(mid + half * x))
        .sum::<f64>()
}

/// The sum of cosines and its derivative at `x0 + i dx`, `i < points`.
///
/// Each cosine is advanced along the grid by a complex rotation, re-anchored with an exact
/// `sin_cos` at the start of every block of [`BLOCK`] points, so round-off stays below 1e-13 of
/// the amplitude. Eight cosines are advanced together so that their rotation chains overlap in
/// the processor (one chain alone is bound by multiply latency); a block's partial sums stay in
/// L1 cache. The summation order is fixed by this code, so the result is deterministic.
fn evaluate_on_grid(h: &[Harmonic], x0: f64, dx: f64, points: usize) -> (Vec<f64>, Vec<f64>) {
    const LANES: usize = 8;
    let mut r = vec![0.0; points];
    let mut dr = vec![0.0; points];
    // Per lane group: amplitude, amplitude * wavenumber, wavenumber, phase, and the step.
    struct Group {
        a: [f64; LANES],
        aw: [f64; LANES],
        w: [f64; LANES],
        phase: [f64; LANES],
        step_s: [f64; LANES],
        step_c: [f64; LANES],
    }
    let groups: Vec<Group> = h
        .chunks(LANES)
        .map(|chunk| {
            let mut g = Group {
                a: [0.0; LANES],
                aw: [0.0; LANES],
                w: [0.0; LANES],
                phase: [0.0; LANES],
                step_s: [0.0; LANES],
                step_c: [1.0; LANES],
            };
            for (j, c) in chunk.iter().enumerate() {
                g.a[j] = c.amplitude;
                g.aw[j] = c.amplitude * c.wavenumber;
                g.w[j] = c.wavenumber;
                g.phase[j] = c.phase;
                (g.step_s[j], g.step_c[j]) = (c.wavenumber * dx).sin_cos();
            }
            g
        })
        .collect();
    for (block, (rb, drb)) in r.chunks_mut(BLOCK).zip(dr.chunks_mut(BLOCK)).enumerate() {
        let x = x0 + (block * BLOCK) as f64 * dx;
        for g in &groups {
            let mut s = [0.0; LANES];
            let mut co = [0.0; LANES];
            for j in 0..LANES {
                (s[j], co[j]) = (g.w[j] * x + g.phase[j]).sin_cos();
            }
            for (ri, dri) in rb.iter_mut().zip(drb.iter_mut()) {
                let mut term_r = [0.0; LANES];
                let mut term_dr = [0.0; LANES];
                for j in 0..LANES {
                    term_r[j] = g.a[j] * co[j];
                    term_dr[j] = g.aw[j] * s[j];
                    let next_c = co[j] * g.step_c[j] - s[j] * g.step_s[j];
                    s[j] = s[j] * g.step_c[j] + co[j] * g.step_s[j];
                    co[j] = next_c;
                }
                *ri += pairwise_sum8(&term_r);
                *dri -= pairwise_sum8(&term_dr);
            }
        }
    }
    (r, dr)
}

/// `((t0 + t1) + (t2 + t3)) + ((t4 + t5) + (t6 + t7))`: a fixed order with a short dependency
/// chain.
#[inline(always)]
fn pairwise_sum8(t: &[f64; 8]) -> f64 {
    ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]))
}

/// Grid points per re-anchoring block of [`evaluate_on_grid`].
const BLOCK: usize = 512;

/// Values and slopes on a uniform grid, read back by cubic Hermite interpolation.
#[derive(Debug, Clone, PartialEq)]
struct HermiteGrid {
    x0: f64,
    dx: f64,
    r: Vec<f64>,
    dr: Vec<f64>,
}

impl HermiteGrid {
    fn end(&self) -> f64 {
        self.x0 + (self.r.len() - 1) as f64 * self.dx
    }

    /// Interval index and local coordinate in `[0, 1]`, or `None` outside the grid.
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let t = (x - self.x0) / self.dx;
        let last = self.r.len() - 1;
        if !(t >= 0.0 && t <= last as f64) {
            return None;
        }
        let i = (t.floor() as usize).min(last - 1);
        Some((i, t - i as f64))
    }

    fn at(&self, x: f64) -> f64 {
        match self.locate(x) {
            Some((i, u)) => {
                let (u2, u3) = (u * u, u * u * u);
                let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
                let h10 = u3 - 2.0 * u2 + u;
                let h01 = -2.0 * u3 + 3.0 * u2;
                let h11 = u3 - u2;
                h00 * self.r[i]
                    + h10 * self.dx * self.dr[i]
                    + h01 * self.r[i + 1]
                    + h11 * self.dx * self.dr[i + 1]
            }
            None if x < self.x0 => self.r[0],
            None if x > self.x0 => self.r[self.r.len() - 1],
            None => f64::NAN,
        }
    }

    fn slope(&self, x: f64) -> f64 {
        match self.locate(x) {
            Some((i, u)) => {
                let u2 = u * u;
                let g00 = 6.0 * u2 - 6.0 * u;
                let g10 = 3.0 * u2 - 4.0 * u + 1.0;
                let g01 = -6.0 * u2 + 6.0 * u;
                let g11 = 3.0 * u2 - 2.0 * u;
                (g00 * self.r[i] + g01 * self.r[i + 1]) / self.dx
                    + g10 * self.dr[i]
                    + g11 * self.dr[i + 1]
            }
            None if x.is_nan() => f64::NAN,
            None => 0.0,
        }
    }
}

/// A random profile drawn from a spectrum: its cosines and their values on a grid.
///
/// Outside its grid `start..end` the profile holds its end values (slope 0), so it stays
/// continuous for wheels that have not yet entered or have left the generated stretch.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomProfile {
    spec: RandomProfileSpec,
    harmonics: Vec<Harmonic>,
    grid: HermiteGrid,
}

impl RandomProfile {
    /// Irregularity `r(x)`, m, positive downward, at `x` m (cubic Hermite interpolation).
    pub fn at(&self, x: f64) -> f64 {
        self.grid.at(x)
    }

    /// Slope `dr/dx`, dimensionless, at `x` m (derivative of the interpolant, continuous).
    pub fn slope(&self, x: f64) -> f64 {
        self.grid.slope(x)
    }

    /// The exact sum of cosines at `x`, m: slow (one cosine per component), for checks.
    pub fn exact_at(&self, x: f64) -> f64 {
        self.harmonics
            .iter()
            .map(|c| c.amplitude * (c.wavenumber * x + c.phase).cos())
            .sum()
    }

    /// The values at the grid points `start + i spacing`, m.
    pub fn samples(&self) -> &[f64] {
        &self.grid.r
    }

    /// First grid point, m.
    pub fn start(&self) -> f64 {
        self.grid.x0
    }

    /// Last grid point, m.
    pub fn end(&self) -> f64 {
        self.grid.end()
    }

    /// Grid spacing, m.
    pub fn spacing(&self) -> f64 {
        self.grid.dx
    }

    /// The cosines.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }

    /// What was generated.
    pub fn spec(&self) -> &RandomProfileSpec {
        &self.spec
    }

    /// Mean square the cosines carry, `sum a_k^2 / 2`, m^2. It equals the band variance of the
    /// spectrum to quadrature accuracy; a finite stretch scatters around it.
    pub fn nominal_variance(&self) -> f64 {
        self.harmonics
            .iter()
            .map(|c| 0.5 * c.amplitude * c.amplitude)
            .sum()
    }
}

// ---------------------------------------------------------------------------------------------
// Measured profile
// ---------------------------------------------------------------------------------------------

/// A measured irregularity: points `(x_i, r_i)` with strictly increasing `x`, linearly
/// interpolated. Outside the measured range it holds the end values.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    source: String,
    x: Vec<f64>,
    r: Vec<f64>,
}

impl MeasuredProfile {
    /// A profile from positions `x` m (strictly increasing) and irregularities `r` m (positive
    /// downward); `source` names it in error messages.
    pub fn from_points(
        source: &str,
        x: Vec<f64>,
        r: Vec<f64>,
    ) -> Result<MeasuredProfile, IrregularityError> {
        let csv = |line: usize, problem| IrregularityError::Csv {
            file: source.to_string(),
            line,
            problem,
        };
        if x.len() != r.len() {
            return Err(IrregularityError::InvalidParameter {
                name: "number of irregularity values",
                value: r.len() as f64,
                requirement: "must equal the number of positions",
            });
        }
        if x.len() < 2 {
            return Err(csv(1, CsvProblem::TooFewRows { rows: x.len() }));
        }
        for (i, (&xi, &ri)) in x.iter().zip(&r).enumerate() {
            if !xi.is_finite() {
                return Err(csv(
                    i + 1,
                    CsvProblem::BadNumber {
                        column: 1,
                        text: xi.to_string(),
                    },
                ));
            }
            if !ri.is_finite() {
                return Err(csv(
                    i + 1,
                    CsvProblem::BadNumber {
                        column: 2,
                        text: ri.to_string(),
                    },
                ));
            }
            if i > 0 && xi <= x[i - 1] {
                return Err(csv(
                    i + 1,
                    CsvProblem::NotIncreasing {
                        previous_m: x[i - 1],
                        x_m: xi,
                    },
                ));
            }
        }
        Ok(MeasuredProfile {
            source: source.to_string(),
            x,
            r,
        })
    }

    /// Reads a CSV file; see [`MeasuredProfile::parse_csv`] for the format.
    pub fn read_csv(path: &Path) -> Result<MeasuredProfile, IrregularityError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| IrregularityError::Io {
            file: file.clone(),
            source,
        })?;
        Self::parse_csv(&text, &file)
    }

    /// Parses CSV text; `file` names it in error messages.
    ///
    /// Format: a header line, then one row per point, with the position and the irregularity,
    /// separated by a comma (or a semicolon or tab, if the header uses one). The header names
    /// each column's length unit as `x [m]`, `x (m)` or `x_m`; any length unit of the crate's
    /// unit grammar is accepted, such as `m`, `mm`, `um` or `km`. Positions must increase strictly.
    /// The irregularity must be **positive downward** (a dip positive); negate a record that is
    /// positive upward first. Blank lines and lines starting with `#` are skipped. Example:
    ///
    /// ```text
    /// # track 2, left rail, 2024-05-03
    /// position [m],irregularity [mm]
    /// 0.0,0.00
    /// 0.25,0.41
    /// ```
    pub fn parse_csv(text: &str, file: &str) -> Result<MeasuredProfile, IrregularityError> {
        let err = |line: usize, problem| IrregularityError::Csv {
            file: file.to_string(),
            line,
            problem,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_start_matches('\u{feff}').trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));

        let (header_line, header) = lines.next().ok_or_else(|| err(1, CsvProblem::Empty))?;
        let sep = [',', ';', '\t']
            .into_iter()
            .find(|&c| header.contains(c))
            .unwrap_or(',');
        let names: Vec<&str> = header.split(sep).map(str::trim).collect();
        if names.iter().all(|n| n.parse::<f64>().is_ok()) {
            return Err(err(header_line, CsvProblem::NoHeader));
        }
        if names.len() != 2 {
            return Err(err(
                header_line,
                CsvProblem::HeaderColumns { found: names.len() },
            ));
        }
        let scale_x = column_unit(names[0], 1).map_err(|p| err(header_line, p))?;
        let scale_r = column_unit(names[1], 2).map_err(|p| err(header_line, p))?;

        let (mut xs, mut rs) = (Vec::new(), Vec::new());
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(sep).map(str::trim).collect();
            if fields.len() != 2 {
                return Err(err(
                    line,
                    CsvProblem::FieldCount {
                        found: fields.len(),
                    },
                ));
            }
            let number = |column: usize| {
                let text = fields[column - 1];
                text.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        err(
                            line,
                            CsvProblem::BadNumber {
                                column,
                                text: text.to_string(),
                            },
                        )
                    })
            };
            let x = number(1)? * scale_x;
            let r = number(2)? * scale_r;
            if let Some(&previous) = xs.last() {
                if x <= previous {
                    return Err(err(
                        line,
                        CsvProblem::NotIncreasing {
                            previous_m: previous,
                            x_m: x,
                        },
                    ));
                }
            }
            xs.push(x);
            rs.push(r);
        }
        if xs.len() < 2 {
            return Err(err(header_line, CsvProblem::TooFewRows { rows: xs.len() }));
        }
        Ok(MeasuredProfile {
            source: file.to_string(),
            x: xs,
            r: rs,
        })
    }

    /// Irregularity `r(x)`, m, positive downward (linear interpolation; end values outside).
    pub fn at(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x <= self.x[0] {
            return self.r[0];
        }
        if x >= self.x[n - 1] {
            return self.r[n - 1];
        }
        let i = self.x.partition_point(|&xi| xi <= x) - 1;
        let u = (x - self.x[i]) / (self.x[i + 1] - self.x[i]);
        self.r[i] + u * (self.r[i + 1] - self.r[i])
    }

    /// Slope `dr/dx` at `x`: that of the segment containing `x` (the right one at a point),
    /// 0 outside the measured range.
    pub fn slope(&self, x: f64) -> f64 {
        let n = self.x.len();
        if !(x >= self.x[0] && x < self.x[n - 1]) {
            return 0.0;
        }
        let i = self.x.partition_point(|&xi| xi <= x) - 1;
        (self.r[i + 1] - self.r[i]) / (self.x[i + 1] - self.x[i])
    }

    /// Where the profile came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Positions, m.
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// Irregularities, m.
    pub fn values(&self) -> &[f64] {
        &self.r
    }
}

/// SI scale of the unit a CSV heading names: `name [unit]`, `name (unit)` or `name_unit`.
fn column_unit(name: &str, column: usize) -> Result<f64, CsvProblem> {
    let bracketed = |open: char, close: char| {
        let end = name.rfind(close)?;
        let start = name[..end].rfind(open)?;
        Some(name[start + open.len_utf8()..end].trim())
    };
    let unit = bracketed('[', ']')
        .or_else(|| bracketed('(', ')'))
        .or_else(|| name.rsplit_once('_').map(|(_, u)| u.trim()))
        .filter(|u| !u.is_empty())
        .ok_or_else(|| CsvProblem::MissingUnit {
            column,
            name: name.to_string(),
        })?;
    let unknown = || CsvProblem::UnknownUnit {
        column,
        unit: unit.to_string(),
    };
    match parse_quantity(&format!("1 {unit}")) {
        Ok((scale, dim)) if dim == Dim::new(1, 0, 0) => Ok(scale),
        _ => Err(unknown()),
    }
}

// ---------------------------------------------------------------------------------------------
// Isolated defects
// ---------------------------------------------------------------------------------------------

/// A dipped rail joint: a symmetric V of depth `h` whose two straight ramps each run over
/// `a` on either side of the joint, so each ramp slopes at `alpha = atan(h / a)` and the total
/// angle is `2 alpha` (Jenkins et al. 1974).
/// `r(x) = h (1 - |x - x_j| / a)` for `|x - x_j| < a`, else 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DippedJoint {
    position: f64,
    depth: f64,
    half_length: f64,
}

impl DippedJoint {
    /// A joint at `position` with depth `depth` (> 0) and ramp length `half_length` (> 0) on
    /// each side.
    pub fn from_depth(
        position: Length,
        depth: Length,
        half_length: Length,
    ) -> Result<Self, IrregularityError> {
        Ok(DippedJoint {
            position: finite("joint position", position.value())?,
            depth: positive("joint depth", depth.value())?,
            half_length: positive("joint ramp length", half_length.value())?,
        })
    }

    /// A joint at `position` of total angle `2 alpha` = `total_angle` (0 < `total_angle` < pi),
    /// with ramp length `half_length` on each side: depth `h = a tan(alpha)`.
    pub fn from_total_angle(
        position: Length,
        total_angle: Angle,
        half_length: Length,
    ) -> Result<Self, IrregularityError> {
        let two_alpha = total_angle.value();
        if !(two_alpha.is_finite() && two_alpha > 0.0 && two_alpha < PI) {
            return Err(IrregularityError::InvalidParameter {
                name: "joint total angle 2 alpha",
                value: two_alpha,
                requirement: "must be in (0, pi) rad",
            });
        }
        let a = positive("joint ramp length", half_length.value())?;
        Ok(DippedJoint {
            position: finite("joint position", position.value())?,
            depth: a * (0.5 * two_alpha).tan(),
            half_length: a,
        })
    }

    /// Position of the joint (bottom of the V), m.
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Depth `h`, m.
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// Ramp length `a` on each side, m.
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// Total angle `2 alpha = 2 atan(h / a)`, rad.
    pub fn total_angle(&self) -> f64 {
        2.0 * (self.depth / self.half_length).atan()
    }

    fn at(&self, x: f64) -> f64 {
        let s = (x - self.position).abs();
        if s < self.half_length {
            self.depth * (1.0 - s / self.half_length)
        } else {
            0.0
        }
    }

    /// `+h/a` on the approach, `-h/a` on the far ramp, 0 at the bottom (mean of both sides).
    fn slope(&self, x: f64) -> f64 {
        let d = x - self.position;
        if d.abs() >= self.half_length || d == 0.0 {
            0.0
        } else {
            -d.signum() * self.depth / self.half_length
        }
    }
}

/// A smooth cosine-shaped dip of depth `d` over length `L` centred on `x_c`:
/// `r(x) = (d/2) (1 + cos(2 pi (x - x_c) / L))` for `|x - x_c| < L/2`, else 0 (positive: a dip).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineDip {
    centre: f64,
    length: f64,
    depth: f64,
}

impl CosineDip {
    /// A dip centred at `centre`, `length` long (> 0) and `depth` deep (> 0).
    pub fn new(centre: Length, length: Length, depth: Length) -> Result<Self, IrregularityError> {
        Ok(CosineDip {
            centre: finite("dip centre", centre.value())?,
            length: positive("dip length", length.value())?,
            depth: positive("dip depth", depth.value())?,
        })
    }

    /// Centre, m.
    pub fn centre(&self) -> f64 {
        self.centre
    }

    /// Length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Depth, m.
    pub fn depth(&self) -> f64 {
        self.depth
    }
}

/// A smooth cosine-shaped bump of height `h` over length `L` centred on `x_c`. The rail top
/// rises, so `r` is negative: `r(x) = -(h/2) (1 + cos(2 pi (x - x_c) / L))` for
/// `|x - x_c| < L/2`, else 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bump {
    centre: f64,
    length: f64,
    height: f64,
}

impl Bump {
    /// A bump centred at `centre`, `length` long (> 0) and `height` high (> 0, upward).
    pub fn new(centre: Length, length: Length, height: Length) -> Result<Self, IrregularityError> {
        Ok(Bump {
            centre: finite("bump centre", centre.value())?,
            length: positive("bump length", length.value())?,
            height: positive("bump height", height.value())?,
        })
    }

    /// Centre, m.
    pub fn centre(&self) -> f64 {
        self.centre
    }

    /// Length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Height (upward), m.
    pub fn height(&self) -> f64 {
        self.height
    }
}

/// `(a/2)(1 + cos(2 pi s / L))` for `|s| < L/2`, else 0, and its derivative in `s`.
fn raised_cosine(s: f64, length: f64, amplitude: f64) -> (f64, f64) {
    if s.abs() >= 0.5 * length {
        return (0.0, 0.0);
    }
    let k = TAU / length;
    let (sin, cos) = (k * s).sin_cos();
    (0.5 * amplitude * (1.0 + cos), -0.5 * amplitude * k * sin)
}

/// An isolated defect of the rail top.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defect {
    /// V-shaped dipped joint.
    DippedJoint(DippedJoint),
    /// Cosine dip (positive `r`).
    CosineDip(CosineDip),
    /// Cosine bump (negative `r`).
    Bump(Bump),
}

impl Defect {
    /// Contribution to `r(x)`, m, positive downward.
    pub fn at(&self, x: f64) -> f64 {
        match self {
            Defect::DippedJoint(j) => j.at(x),
            Defect::CosineDip(d) => raised_cosine(x - d.centre, d.length, d.depth).0,
            Defect::Bump(b) => -raised_cosine(x - b.centre, b.length, b.height).0,
        }
    }

    /// Contribution to `dr/dx`, dimensionless.
    pub fn slope(&self, x: f64) -> f64 {
        match self {
            Defect::DippedJoint(j) => j.slope(x),
            Defect::CosineDip(d) => raised_cosine(x - d.centre, d.length, d.depth).1,
            Defect::Bump(b) => -raised_cosine(x - b.centre, b.length, b.height).1,
        }
    }

    /// The stretch `[from, to]`, m, outside which the defect contributes nothing.
    pub fn extent(&self) -> (f64, f64) {
        let (c, half) = match self {
            Defect::DippedJoint(j) => (j.position, j.half_length),
            Defect::CosineDip(d) => (d.centre, 0.5 * d.length),
            Defect::Bump(b) => (b.centre, 0.5 * b.length),
        };
        (c - half, c + half)
    }

    /// A one-line description with the defect's parameters in mm, mrad and m, for labels.
    pub fn label(&self) -> String {
        let (a, b) = self.extent();
        match self {
            Defect::DippedJoint(j) => format!(
                "dipped joint at {:.2} m: {:.1} mrad, {:.2} mm deep ({a:.2}..{b:.2} m)",
                j.position,
                j.total_angle() * 1e3,
                j.depth * 1e3
            ),
            Defect::CosineDip(d) => format!(
                "cosine dip at {:.2} m: {:.2} mm deep ({a:.2}..{b:.2} m)",
                d.centre,
                d.depth * 1e3
            ),
            Defect::Bump(d) => format!(
                "bump at {:.2} m: {:.2} mm high ({a:.2}..{b:.2} m)",
                d.centre,
                d.height * 1e3
            ),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The whole profile
// ---------------------------------------------------------------------------------------------

/// The distributed part of the rail irregularity.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileBase {
    /// A perfectly smooth rail: `r = 0`.
    Smooth,
    /// A random profile from a spectrum.
    Random(RandomProfile),
    /// A measured profile.
    Measured(MeasuredProfile),
}

/// A raised-cosine window that brings the distributed profile in from zero:
/// `w = 0` for `x <= from`, `w = (1 - cos(pi (x - from) / L)) / 2` on `from..from + L` and
/// `w = 1` beyond.
///
/// `w` and `dw/dx` are continuous, so wheels standing at or behind `from` at t = 0 start on a
/// level, straight rail. That is the state the run starts in: at rest vertically, in static
/// equilibrium. On an unfaded profile a wheel that moves at speed `v` along a slope `r'`
/// would need a vertical velocity `v r'` at t = 0. Starting it at rest instead is an impact.
/// On FRA class 6 at 20 m/s, that start alone changed a wheel force by 13.8 kN within 2 ms
/// (`docs/model.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FadeIn {
    from: f64,
    length: f64,
}

impl FadeIn {
    /// The window from `from` over `length` (> 0).
    pub fn new(from: Length, length: Length) -> Result<FadeIn, IrregularityError> {
        Ok(FadeIn {
            from: finite("fade-in start", from.value())?,
            length: positive("fade-in length", length.value())?,
        })
    }

    /// Where the window starts (w = 0 up to here), m.
    pub fn from(&self) -> f64 {
        self.from
    }

    /// Its length, m (w = 1 from `from + length`).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// `(w, dw/dx)` at `x` m; `dw/dx` in 1/m.
    pub fn weight(&self, x: f64) -> (f64, f64) {
        let s = x - self.from;
        if s <= 0.0 {
            (0.0, 0.0)
        } else if s >= self.length {
            (1.0, 0.0)
        } else {
            let k = PI / self.length;
            let (sin, cos) = (k * s).sin_cos();
            (0.5 * (1.0 - cos), 0.5 * k * sin)
        }
    }
}

/// The rail irregularity felt by the wheels: a distributed base, optionally faded in, plus
/// isolated defects, summed.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The distributed part.
    pub base: ProfileBase,
    /// The window the base is multiplied by (none: the base as it is). Defects are not
    /// faded: they sit where the scenario puts them.
    pub fade_in: Option<FadeIn>,
    /// Isolated defects, added to the base.
    pub defects: Vec<Defect>,
}

impl Default for Profile {
    fn default() -> Self {
        Profile::smooth()
    }
}

impl Profile {
    /// A smooth rail with no defects.
    pub fn smooth() -> Profile {
        Profile {
            base: ProfileBase::Smooth,
            fade_in: None,
            defects: Vec::new(),
        }
    }

    /// The distributed part alone, unfaded: `(r, dr/dx)` at `x` m.
    fn base_at(&self, x: f64) -> (f64, f64) {
        match &self.base {
            ProfileBase::Smooth => (0.0, 0.0),
            ProfileBase::Random(p) => (p.at(x), p.slope(x)),
            ProfileBase::Measured(p) => (p.at(x), p.slope(x)),
        }
    }

    /// The distributed part with the fade-in applied: `(w r, w' r + w r')`.
    fn faded_base(&self, x: f64) -> (f64, f64) {
        let (w, dw) = self.fade_in.map_or((1.0, 0.0), |f| f.weight(x));
        if w == 0.0 && dw == 0.0 {
            return (0.0, 0.0);
        }
        let (r, dr) = self.base_at(x);
        (w * r, dw * r + w * dr)
    }

    /// True if the rail is smooth and has no defects: `at` is exactly 0 everywhere, so a run
    /// with it can skip the irregularity altogether.
    pub fn is_smooth(&self) -> bool {
        matches!(self.base, ProfileBase::Smooth) && self.defects.is_empty()
    }

    /// Irregularity `r(x)`, m, positive downward, at `x` m along the track.
    pub fn at(&self, x: f64) -> f64 {
        self.faded_base(x).0 + self.defects.iter().map(|d| d.at(x)).sum::<f64>()
    }

    /// Slope `dr/dx`, dimensionless, at `x` m.
    pub fn slope(&self, x: f64) -> f64 {
        self.faded_base(x).1 + self.defects.iter().map(|d| d.slope(x)).sum::<f64>()
    }
}

// ---------------------------------------------------------------------------------------------
// Wheel flats
// ---------------------------------------------------------------------------------------------

/// Depth of a fresh flat, a straight chord of length `length` m across a wheel of radius
/// `radius` m: `d = R - sqrt(R^2 - L^2/4)`, m, which is `L^2 / (8 R)` plus terms of order
/// `L^4 / R^3`.
pub fn fresh_flat_depth(radius: f64, length: f64) -> f64 {
    let half = 0.5 * length;
    // R - sqrt(R^2 - c^2) written without cancellation.
    half * half / (radius + (radius * radius - half * half).sqrt())
}

/// Shape of a wheel flat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlatShape {
    /// A fresh flat: a straight chord with sharp edges, straight after sliding. Its wheel-centre
    /// drop, for a rigid wheel rolling slowly on a rigid rail, is
    /// `g(theta) = R (1 - cos(phi - |theta|))` for `|theta| <= phi`, where `sin(phi) = L / (2R)`
    /// and `theta` is the wheel's rotation from flat-centre-down. The wheel pivots about the
    /// flat's edge, so this is the envelope of the wheel, not the wheel's radial loss
    /// ([`WheelFlat::radial_deficit`]). It peaks at `d = R (1 - cos(phi))`, is continuous, and
    /// the size of its slope jumps from 0 to `sin(phi)` at the edges. The model is derived here
    /// from the chord geometry. Taking the rolled distance as `R theta` while the wheel pivots is
    /// right to order `phi^2`. At speed the wheel may leave the rail at the first edge; the contact
    /// model handles that, not this geometry.
    Fresh,
    /// A rounded (worn) flat, the usual model of a flat after some running:
    /// `g(s) = (d/2) (1 + cos(2 pi s / L))` for `|s| < L/2`, where `s` is the rolled distance
    /// from the flat centre. It is applied directly as the wheel's extra drop. This haversine is
    /// the usual rounded-flat model of the vehicle-track literature (Zhai, *Vehicle-Track Coupled
    /// Dynamics*, 2020, among others), but this session could not check the original texts
    /// (Lyon 1972; Newton & Clark 1979). So length and depth are independent inputs, and no
    /// length-depth relation is built in.
    Rounded,
}

/// A flat on one wheel, as an extra wheel-rail gap that repeats every turn of the wheel.
///
/// Pure rolling is assumed, so the wheel turns by `s / R` when it has travelled `s`. The gap has
/// the same sign as the rail irregularity `r`: positive means material is missing and the wheel
/// must move down to keep contact (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelFlat {
    shape: FlatShape,
    radius: f64,
    length: f64,
    depth: f64,
    first_centre: f64,
}

impl WheelFlat {
    /// A fresh flat of chord length `length` (0 < L < 2R) on a wheel of rolling radius `radius`.
    /// Its centre is at the contact when the wheel has travelled `first_centre`. The depth follows
    /// from the geometry ([`fresh_flat_depth`]).
    pub fn fresh(
        radius: Length,
        length: Length,
        first_centre: Length,
    ) -> Result<Self, IrregularityError> {
        let r = positive("wheel radius", radius.value())?;
        let l = positive("flat length", length.value())?;
        if l >= 2.0 * r {
            return Err(IrregularityError::InvalidParameter {
                name: "flat length",
                value: l,
                requirement: "must be shorter than the wheel diameter",
            });
        }
        Ok(WheelFlat {
            shape: FlatShape::Fresh,
            radius: r,
            length: l,
            depth: fresh_flat_depth(r, l),
            first_centre: finite("first flat contact", first_centre.value())?,
        })
    }

    /// A rounded flat `length` long (rolled distance, 0 < L < 2 pi R) and `depth` deep
    /// (0 < d < R), on a wheel of rolling radius `radius`. Its centre is at the contact when the
    /// wheel has travelled `first_centre`.
    pub fn rounded(
        radius: Length,
        length: Length,
        depth: Length,
        first_centre: Length,
    ) -> Result<Self, IrregularityError> {
        let r = positive("wheel radius", radius.value())?;
        let l = positive("flat length", length.value())?;
        let d = positive("flat depth", depth.value())?;
        if l >= TAU * r {
            return Err(IrregularityError::InvalidParameter {
                name: "flat length",
                value: l,
                requirement: "must be shorter than the wheel circumference",
            });
        }
        if d >= r {
            return Err(IrregularityError::InvalidParameter {
                name: "flat depth",
                value: d,
                requirement: "must be smaller than the wheel radius",
            });
        }
        Ok(WheelFlat {
            shape: FlatShape::Rounded,
            radius: r,
            length: l,
            depth: d,
            first_centre: finite("first flat contact", first_centre.value())?,
        })
    }

    /// The shape.
    pub fn shape(&self) -> FlatShape {
        self.shape
    }

    /// Wheel rolling radius `R`, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Flat length `L`, m: the chord for a fresh flat, the rolled distance for a rounded one.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Flat depth `d`, m: the largest gap.
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// The period of the gap in travelled distance, `2 pi R`, m.
    pub fn circumference(&self) -> f64 {
        TAU * self.radius
    }

    /// Wheel rotation from "flat centre down" after travelling `distance` m, rad, wrapped into
    /// `[-pi, pi)`.
    pub fn angle(&self, distance: f64) -> f64 {
        let turns = (distance - self.first_centre) / self.circumference();
        TAU * (turns - (turns + 0.5).floor())
    }

    /// Half-angle `phi` of the fresh flat's chord, `asin(L / 2R)`, rad.
    fn half_angle(&self) -> f64 {
        (0.5 * self.length / self.radius).asin()
    }

    /// Extra wheel-rail gap at wheel rotation `theta` rad from flat-centre-down, m (>= 0).
    pub fn gap_at_angle(&self, theta: f64) -> f64 {
        let theta = theta - TAU * ((theta / TAU) + 0.5).floor();
        match self.shape {
            FlatShape::Fresh => {
                let phi = self.half_angle();
                let e = phi - theta.abs();
                if e > 0.0 {
                    // R (1 - cos e) without cancellation.
                    2.0 * self.radius * (0.5 * e).sin().powi(2)
                } else {
                    0.0
                }
            }
            FlatShape::Rounded => raised_cosine(self.radius * theta, self.length, self.depth).0,
        }
    }

    /// Extra wheel-rail gap after the wheel has travelled `distance` m, m (>= 0); periodic with
    /// [`WheelFlat::circumference`].
    pub fn gap(&self, distance: f64) -> f64 {
        self.gap_at_angle(self.angle(distance))
    }

    /// Rate of change of the gap with travelled distance, `dg/ds`, dimensionless.
    pub fn gap_slope(&self, distance: f64) -> f64 {
        let theta = self.angle(distance);
        match self.shape {
            FlatShape::Fresh => {
                let e = self.half_angle() - theta.abs();
                if e > 0.0 && theta != 0.0 {
                    -theta.signum() * e.sin()
                } else {
                    0.0
                }
            }
            FlatShape::Rounded => raised_cosine(self.radius * theta, self.length, self.depth).1,
        }
    }

    /// Radial loss of wheel material at angle `theta` from the flat centre, m: for a fresh flat
    /// `R - R cos(phi) / cos(theta)` within the chord, for a rounded one the same as
    /// [`WheelFlat::gap_at_angle`]. It is the shape of the wheel, not the gap that a point contact
    /// feels.
    pub fn radial_deficit(&self, theta: f64) -> f64 {
        let theta = theta - TAU * ((theta / TAU) + 0.5).floor();
        match self.shape {
            FlatShape::Fresh => {
                let phi = self.half_angle();
                if theta.abs() < phi {
                    // R (cos(theta) - cos(phi)) / cos(theta), without cancellation.
                    let t = theta.abs();
                    2.0 * self.radius * (0.5 * (phi + t)).sin() * (0.5 * (phi - t)).sin() / t.cos()
                } else {
                    0.0
                }
            }
            FlatShape::Rounded => self.gap_at_angle(theta),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Q;

    fn m(v: f64) -> Length {
        Q::si(v)
    }

    /// Adaptive Simpson, independent of the closed forms it checks.
    fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let n = n + n % 2;
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    /// Log-spaced composite Simpson over `[a, b]` (the spectra span decades).
    fn integrate_log(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let g = |u: f64| {
            let w = u.exp();
            f(w) * w
        };
        simpson(&g, a.ln(), b.ln(), 20_000)
    }

    // ---- random numbers -------------------------------------------------------------------

    /// SplitMix64 from state 0: the first outputs published with Vigna's splitmix64.c.
    #[test]
    fn splitmix64_reference_outputs() {
        let mut sm = SplitMix64(0);
        let got: Vec<u64> = (0..4).map(|_| sm.next_u64()).collect();
        assert_eq!(
            got,
            [
                0xE220_A839_7B1D_CDAF,
                0x6E78_9E6A_A1B9_65F4,
                0x06C4_5D18_8009_454F,
                0xF88B_B8A8_724C_81EC
            ]
        );
    }

    /// xoshiro256** from state {1, 2, 3, 4}: the published known-answer vector (also the test
    /// vector of the `rand_xoshiro` crate).
    #[test]
    fn xoshiro256starstar_reference_outputs() {
        let mut x = Xoshiro256StarStar([1, 2, 3, 4]);
        let got: Vec<u64> = (0..6).map(|_| x.next_u64()).collect();
        assert_eq!(
            got,
            [
                11520,
                0,
                1509978240,
                1215971899390074240,
                1216172134540287360,
                607988272756665600
            ]
        );
    }

    // ---- spectra --------------------------------------------------------------------------

    /// FRA class 6 at Omega = 1 rad/m by hand: 0.25 * 0.0339 cm^2 * 0.8245^2 / (1 * (1 +
    /// 0.8245^2)) = 3.4297e-3 cm^2/(rad/m) = 3.4297e-7 m^2/(rad/m). Pins the cm^2 -> m^2 step.
    #[test]
    fn fra_class6_value_by_hand() {
        let s = Spectrum::Fra(FraClass::new(6).unwrap()).psd(1.0);
        let by_hand = 0.25 * 0.0339e-4 * 0.8245f64.powi(2) / (1.0 + 0.8245f64.powi(2));
        assert!((s - by_hand).abs() < 1e-15 * by_hand.max(1e-30));
        assert!((s - 3.4297e-7).abs() < 1e-10, "{s}");
        assert!(FraClass::new(0).is_err() && FraClass::new(7).is_err());
    }

    /// The closed-form band variance against independent quadrature, for every spectrum.
    #[test]
    fn closed_form_variance_matches_quadrature() {
        let band = WavelengthBand::default();
        let mut spectra: Vec<Spectrum> = (1..=6)
            .map(|c| Spectrum::Fra(FraClass::new(c).unwrap()))
            .collect();
        spectra.push(Spectrum::German(Interference::Low));
        spectra.push(Spectrum::German(Interference::High));
        for s in spectra {
            let exact = s.variance(&band);
            let numeric = integrate_log(&|w| s.psd(w), band.omega_min(), band.omega_max());
            let rel = (exact - numeric).abs() / numeric;
            eprintln!(
                "{:40} band 1-120 m: variance {:.4e} m^2, RMS {:.3} mm (quadrature rel. diff {:.1e})",
                s.label(),
                exact,
                exact.sqrt() * 1e3,
                rel
            );
            assert!(rel < 1e-9, "{}: {exact} vs {numeric}", s.label());
        }
    }

    /// The three conventions carry the same variance: one-sided per rad/m, one-sided per
    /// cycle/m, and two-sided per rad/m over both signs.
    #[test]
    fn conventions_carry_the_same_variance() {
        let s = Spectrum::German(Interference::High);
        let band = WavelengthBand::new(m(2.0), m(80.0)).unwrap();
        let per_rad = s.variance(&band);
        let (n_lo, n_hi) = (1.0 / band.lambda_max(), 1.0 / band.lambda_min());
        let per_cycle = integrate_log(&|n| s.psd_per_cycle(n), n_lo, n_hi);
        let two_sided = 2.0
            * integrate_log(
                &|w| one_sided_to_two_sided(s.psd(w)),
                band.omega_min(),
                band.omega_max(),
            );
        assert!((per_cycle - per_rad).abs() < 1e-9 * per_rad);
        assert!((two_sided - per_rad).abs() < 1e-9 * per_rad);
        let w = 0.3;
        assert!((per_cycle_to_per_rad(per_rad_to_per_cycle(s.psd(w))) - s.psd(w)).abs() < 1e-20);
        assert_eq!(two_sided_to_one_sided(one_sided_to_two_sided(2.5)), 2.5);
    }

    /// Ordering of the FRA classes: the RMS in the band falls from class 1 to class 6, and the
    /// German high-interference level is rougher than the low one.
    #[test]
    fn fra_classes_are_ordered() {
        let band = WavelengthBand::default();
        let rms: Vec<f64> = (1..=6)
            .map(|c| Spectrum::Fra(FraClass::new(c).unwrap()).rms(&band))
            .collect();
        assert!(rms.windows(2).all(|p| p[1] < p[0]), "{rms:?}");
        assert!(
            Spectrum::German(Interference::High).rms(&band)
                > Spectrum::German(Interference::Low).rms(&band)
        );
    }

    // ---- random profiles ------------------------------------------------------------------

    fn class(c: u8) -> Spectrum {
        Spectrum::Fra(FraClass::new(c).unwrap())
    }

    /// The cosines carry the band variance: `sum a_k^2 / 2 = integral of S` (one-sided per
    /// rad/m). This is the convention, proved on the generator itself.
    #[test]
    fn harmonics_carry_the_band_variance() {
        for s in [class(4), Spectrum::German(Interference::Low)] {
            let p = RandomProfileSpec::new(s, 1, m(0.0), m(10.0))
                .generate()
                .unwrap();
            let target = s.variance(&WavelengthBand::default());
            let rel = (p.nominal_variance() - target).abs() / target;
            assert!(rel < 1e-10, "{}: {rel:e}", s.label());
        }
    }

    /// Realised RMS against the integral of the spectrum, 10 km of track, 8 seeds.
    ///
    /// Tolerance 3 %: the amplitudes are fixed, so only the phases are random, and over a
    /// finite length L the mean square differs from `sum a_k^2 / 2` by cross terms of order
    /// `a_j a_k / ((Omega_j - Omega_k) L)`. With a wavenumber step of 3e-3 rad/m and L = 10 km
    /// that is about 1/30 per neighbouring pair, with random signs. The variance sits mostly in
    /// the longest waves (S ~ Omega^-2), so a few dozen cosines dominate and the expected scatter
    /// is about 1 %; 3 % leaves room for the worst of 8 seeds.
    #[test]
    fn realised_rms_matches_integral_of_spectrum() {
        let band = WavelengthBand::default();
        for s in [class(6), class(4), Spectrum::German(Interference::Low)] {
            let target = s.rms(&band);
            let mut worst: f64 = 0.0;
            for seed in 0..8 {
                let p = RandomProfileSpec::new(s, seed, m(0.0), m(10_000.0))
                    .with_spacing(m(0.25))
                    .generate()
                    .unwrap();
                let x = p.samples();
                let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
                worst = worst.max((rms / target - 1.0).abs());
            }
            eprintln!(
                "{:40} target RMS {:.3} mm, worst |realised/target - 1| over 8 seeds = {:.2} %",
                s.label(),
                target * 1e3,
                worst * 100.0
            );
            assert!(worst < 0.03, "{}: {worst}", s.label());
        }
    }

    /// In-place radix-2 FFT (forward, no scaling).
    fn fft(re: &mut [f64], im: &mut [f64]) {
        let n = re.len();
        assert!(n.is_power_of_two() && im.len() == n);
        let mut j = 0;
        for i in 1..n {
            let mut bit = n >> 1;
            while j & bit != 0 {
                j ^= bit;
                bit >>= 1;
            }
            j |= bit;
            if i < j {
                re.swap(i, j);
                im.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let ang = -TAU / len as f64;
            for start in (0..n).step_by(len) {
                for k in 0..len / 2 {
                    let (s, c) = (ang * k as f64).sin_cos();
                    let (a, b) = (start + k, start + k + len / 2);
                    let tr = re[b] * c - im[b] * s;
                    let ti = re[b] * s + im[b] * c;
                    re[b] = re[a] - tr;
                    im[b] = im[a] - ti;
                    re[a] += tr;
                    im[a] += ti;
                }
            }
            len <<= 1;
        }
    }

    /// The FFT against a direct DFT, so the Welch test stands on a checked transform.
    #[test]
    fn fft_matches_direct_dft() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|i| ((i * i) as f64 * 0.37).sin()).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im);
        for k in 0..n {
            let (mut dr, mut di) = (0.0, 0.0);
            for (i, v) in x.iter().enumerate() {
                let a = -TAU * (k * i) as f64 / n as f64;
                dr += v * a.cos();
                di += v * a.sin();
            }
            assert!((dr - re[k]).abs() < 1e-10 && (di - im[k]).abs() < 1e-10);
        }
    }

    /// Welch estimate, one-sided per rad/m: Hann window, 50 % overlap, segment mean removed.
    /// Returns (Omega_j, S_j) for the bins `1..nseg/2` and the number of segments.
    fn welch(x: &[f64], dx: f64, nseg: usize) -> (Vec<(f64, f64)>, usize) {
        let w: Vec<f64> = (0..nseg)
            .map(|i| 0.5 - 0.5 * (TAU * i as f64 / nseg as f64).cos())
            .collect();
        let u: f64 = w.iter().map(|v| v * v).sum();
        let mut acc = vec![0.0; nseg / 2];
        let mut segments = 0;
        let mut start = 0;
        while start + nseg <= x.len() {
            let seg = &x[start..start + nseg];
            let mean = seg.iter().sum::<f64>() / nseg as f64;
            let mut re: Vec<f64> = seg.iter().zip(&w).map(|(v, wi)| (v - mean) * wi).collect();
            let mut im = vec![0.0; nseg];
            fft(&mut re, &mut im);
            for (j, a) in acc.iter_mut().enumerate().skip(1) {
                *a += re[j] * re[j] + im[j] * im[j];
            }
            segments += 1;
            start += nseg / 2;
        }
        // One-sided per cycle/m: G = 2 dx |X|^2 / sum(w^2); per rad/m: S = G / (2 pi).
        let d_omega = TAU / (nseg as f64 * dx);
        let est = acc
            .iter()
            .enumerate()
            .skip(1)
            .map(|(j, a)| {
                let g = 2.0 * dx * a / (u * segments as f64);
                (j as f64 * d_omega, per_cycle_to_per_rad(g))
            })
            .collect();
        (est, segments)
    }

    /// Welch estimate of a generated profile against the target spectrum in octave bands.
    ///
    /// 20 km of FRA class 4 and German low-interference track, sampled at 0.25 m, segments of
    /// 4096 points (1024 m, bin 6.1e-3 rad/m), Hann, 50 % overlap: 38 segments. Five octave
    /// bands from 2 Omega_min = 0.105 rad/m up to 3.35 rad/m (wavelengths 60 m down to 1.9 m).
    /// They stay clear of the band edges, where the window's main lobe (+-2 bins) smears the
    /// cut-off. Compared is
    /// the band integral of the estimate against the band integral of S, so leakage between bins
    /// inside a band cancels.
    ///
    /// Tolerance 20 %. With Hann at 50 % overlap each bin's estimate has relative standard
    /// deviation of about `sqrt(1.06 / K)` = 17 % for K = 38 segments. Neighbouring Hann bins are
    /// correlated, so a band of B bins averages about B/2 independent values. The lowest band
    /// (0.105 to 0.209 rad/m) has B = 17, giving about 6 %. 20 % is over 3 standard deviations
    /// there, and far more in the wider bands above.
    #[test]
    fn welch_estimate_matches_target_in_octave_bands() {
        let band = WavelengthBand::default();
        for (s, seed) in [(class(4), 42), (Spectrum::German(Interference::Low), 43)] {
            let dx = 0.25;
            let p = RandomProfileSpec::new(s, seed, m(0.0), m(20_000.0))
                .with_spacing(m(dx))
                .generate()
                .unwrap();
            let (est, segments) = welch(p.samples(), dx, 4096);
            let d_omega = est[1].0 - est[0].0;
            let mut lo = 2.0 * band.omega_min();
            let mut worst: f64 = 0.0;
            let mut report = Vec::new();
            while 2.0 * lo <= band.omega_max() / 1.5 {
                let hi = 2.0 * lo;
                let got: f64 = est
                    .iter()
                    .filter(|(w, _)| *w >= lo && *w < hi)
                    .map(|(_, v)| v * d_omega)
                    .sum();
                let bins = est.iter().filter(|(w, _)| *w >= lo && *w < hi).count();
                // The target summed at the same bins, so both sides see the same discretisation.
                let want: f64 = est
                    .iter()
                    .filter(|(w, _)| *w >= lo && *w < hi)
                    .map(|(w, _)| s.psd(*w) * d_omega)
                    .sum();
                let ratio = got / want;
                report.push(format!("[{lo:.3},{hi:.3}) rad/m ({bins} bins): {ratio:.3}"));
                worst = worst.max((ratio - 1.0).abs());
                lo = hi;
            }
            eprintln!(
                "{} Welch ({segments} segments), estimate/target per octave: {}",
                s.label(),
                report.join("; ")
            );
            assert!(worst < 0.20, "{}: worst octave off by {worst}", s.label());
        }
    }

    /// Same seed, same profile (bit for bit); different seeds differ; class 6 is smoother than
    /// class 4 for the same seed.
    #[test]
    fn seeds_reproduce_and_differ() {
        let spec = RandomProfileSpec::new(class(4), 7, m(0.0), m(200.0));
        let a = spec.generate().unwrap();
        let b = spec.generate().unwrap();
        assert_eq!(a.samples(), b.samples());
        assert!(a
            .samples()
            .iter()
            .zip(b.samples())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        let c = RandomProfileSpec::new(class(4), 8, m(0.0), m(200.0))
            .generate()
            .unwrap();
        let differing = a
            .samples()
            .iter()
            .zip(c.samples())
            .filter(|(x, y)| x != y)
            .count();
        assert!(differing > a.samples().len() * 9 / 10);
        let rms = |p: &RandomProfile| {
            (p.samples().iter().map(|v| v * v).sum::<f64>() / p.samples().len() as f64).sqrt()
        };
        let six = RandomProfileSpec::new(class(6), 7, m(0.0), m(2000.0))
            .generate()
            .unwrap();
        let four = RandomProfileSpec::new(class(4), 7, m(0.0), m(2000.0))
            .generate()
            .unwrap();
        assert!(rms(&six) < rms(&four));
    }

    /// What seed 2024 means, pinned. If this fails, every stored scenario's profile has
    /// changed. Change it only on purpose, and say so in the changelog. The cosines depend only
    /// on integer arithmetic, IEEE `+ - * /` and `sqrt`, so they are pinned bit for bit on every
    /// platform. The profile value also goes through the platform's `sin_cos`, so it gets a
    /// relative tolerance of 1e-12.
    #[test]
    fn seed_meaning_is_pinned() {
        let p = RandomProfileSpec::new(class(4), 2024, m(0.0), m(10.0))
            .generate()
            .unwrap();
        let h = p.harmonics();
        eprintln!(
            "seed 2024: first cosine {:?}; last {:?}; r(0) = {:?}",
            h[0],
            h[h.len() - 1],
            p.at(0.0)
        );
        assert_eq!(h[0].amplitude, 0.00529827757304181);
        assert_eq!(h[0].wavenumber, 0.05252962157948787);
        assert_eq!(h[0].phase, 4.914102934366116);
        let r0 = -0.008031712705206258;
        assert!((p.at(0.0) - r0).abs() < 1e-12 * r0.abs(), "{:?}", p.at(0.0));
    }

    /// Interpolation: between grid points the Hermite interpolant follows the exact sum of
    /// cosines within 0.1 % of the RMS at the default spacing lambda_min / 10, and its slope
    /// follows a central difference of the exact sum within 1 % of the RMS slope. The bound for
    /// the shortest wave alone is `(2 pi / 10)^4 / 384` = 0.04 % of its amplitude; the slope error
    /// is one order lower in `k dx`, so 1 %.
    #[test]
    fn hermite_interpolation_follows_exact_sum() {
        let s = Spectrum::German(Interference::High);
        let band = WavelengthBand::default();
        let p = RandomProfileSpec::new(s, 3, m(5.0), m(50.0))
            .generate()
            .unwrap();
        let rms = s.rms(&band);
        let mut worst: f64 = 0.0;
        let mut worst_slope: f64 = 0.0;
        let mut x = p.start() + 0.0123;
        while x < p.end() {
            worst = worst.max((p.at(x) - p.exact_at(x)).abs());
            let h = 1e-4;
            let fd = (p.exact_at(x + h) - p.exact_at(x - h)) / (2.0 * h);
            worst_slope = worst_slope.max((p.slope(x) - fd).abs());
            x += 0.0371;
        }
        // RMS slope from the cosines: sum (a_k Omega_k)^2 / 2.
        let slope_rms = p
            .harmonics()
            .iter()
            .map(|c| 0.5 * (c.amplitude * c.wavenumber).powi(2))
            .sum::<f64>()
            .sqrt();
        eprintln!(
            "Hermite at dx = {} m: worst |r - exact| = {:.2e} of the RMS, worst slope error = {:.2e} of the RMS slope",
            p.spacing(),
            worst / rms,
            worst_slope / slope_rms
        );
        assert!(worst < 1e-3 * rms, "{worst} vs RMS {rms}");
        assert!(
            worst_slope < 1e-2 * slope_rms,
            "{worst_slope} vs {slope_rms}"
        );
        // Outside the grid the end values hold.
        assert_eq!(p.at(p.start() - 10.0), p.samples()[0]);
        assert_eq!(p.at(p.end() + 10.0), *p.samples().last().unwrap());
    }

    #[test]
    fn bad_random_specs_are_errors() {
        let too_coarse = RandomProfileSpec::new(class(4), 1, m(0.0), m(100.0))
            .with_spacing(m(0.3))
            .generate();
        assert!(matches!(
            too_coarse,
            Err(IrregularityError::GridTooCoarse { .. })
        ));
        let huge = RandomProfileSpec::new(class(4), 1, m(0.0), m(1e7)).generate();
        assert!(matches!(huge, Err(IrregularityError::TooManyPoints { .. })));
        assert!(matches!(
            WavelengthBand::new(m(10.0), m(1.0)),
            Err(IrregularityError::Band { .. })
        ));
        assert!(RandomProfileSpec::new(class(4), 1, m(0.0), m(-1.0))
            .generate()
            .is_err());
        assert!(RationalPsd::new(1e-7, 0.9, 0.8).is_err());
    }

    // ---- measured profile -----------------------------------------------------------------

    #[test]
    fn csv_happy_paths() {
        let text = "\u{feff}# measured 2024\n\nposition [m],irregularity [mm]\n0,0\n1,2\n3,-2\n";
        let p = MeasuredProfile::parse_csv(text, "a.csv").unwrap();
        assert_eq!(p.positions(), [0.0, 1.0, 3.0]);
        assert!((p.at(0.5) - 1e-3).abs() < 1e-15);
        assert!((p.at(2.0) - 0.0).abs() < 1e-15);
        assert!((p.slope(2.0) + 2e-3).abs() < 1e-15);
        assert_eq!(p.at(-5.0), 0.0);
        assert_eq!(p.at(9.0), -2e-3);

        let p = MeasuredProfile::parse_csv("x_mm;r_um\r\n0;0\r\n500;250\r\n", "b.csv").unwrap();
        assert_eq!(p.positions(), [0.0, 0.5]);
        assert!((p.values()[1] - 2.5e-4).abs() < 1e-18);
        let p = MeasuredProfile::parse_csv("x (km)\tr (m)\n0\t0\n0.001\t0.01\n", "c").unwrap();
        assert!((p.positions()[1] - 1.0).abs() < 1e-12);
    }

    fn csv_problem(text: &str) -> (usize, CsvProblem) {
        match MeasuredProfile::parse_csv(text, "t.csv") {
            Err(IrregularityError::Csv {
                file,
                line,
                problem,
            }) => {
                assert_eq!(file, "t.csv");
                (line, problem)
            }
            other => panic!("expected a CSV error, got {other:?}"),
        }
    }

    #[test]
    fn csv_errors_name_line_and_problem() {
        assert_eq!(csv_problem("# only a comment\n").1, CsvProblem::Empty);
        assert_eq!(csv_problem("0,1\n1,2\n"), (1, CsvProblem::NoHeader));
        assert_eq!(
            csv_problem("x [m]\n0\n"),
            (1, CsvProblem::HeaderColumns { found: 1 })
        );
        assert_eq!(
            csv_problem("x,r [mm]\n0,1\n"),
            (
                1,
                CsvProblem::MissingUnit {
                    column: 1,
                    name: "x".into()
                }
            )
        );
        assert_eq!(
            csv_problem("x [m],r [kN]\n0,1\n"),
            (
                1,
                CsvProblem::UnknownUnit {
                    column: 2,
                    unit: "kN".into()
                }
            )
        );
        assert_eq!(
            csv_problem("x [m],r [mm]\n0,1\n1,2,3\n"),
            (3, CsvProblem::FieldCount { found: 3 })
        );
        assert_eq!(
            csv_problem("x [m],r [mm]\n0,1\n\n1,abc\n"),
            (
                4,
                CsvProblem::BadNumber {
                    column: 2,
                    text: "abc".into()
                }
            )
        );
        assert_eq!(
            csv_problem("x [m],r [mm]\n0,1\n2,1\n2,3\n"),
            (
                4,
                CsvProblem::NotIncreasing {
                    previous_m: 2.0,
                    x_m: 2.0
                }
            )
        );
        assert_eq!(
            csv_problem("x [m],r [mm]\n0,1\n"),
            (1, CsvProblem::TooFewRows { rows: 1 })
        );
        let msg = MeasuredProfile::parse_csv("x [m],r [mm]\n0,1\n2,1\n1,3\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            msg,
            "t.csv, line 4: position 1 m does not increase from the previous row's 2 m"
        );
        let missing = MeasuredProfile::read_csv(Path::new("/nonexistent/p.csv")).unwrap_err();
        assert!(missing.to_string().starts_with("/nonexistent/p.csv: "));
    }

    #[test]
    fn csv_file_round_trip() {
        let dir = std::env::temp_dir().join(format!("trackdyn-irr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("profile.csv");
        std::fs::write(&path, "x_m,r_mm\n0,0\n10,1.5\n").unwrap();
        let p = MeasuredProfile::read_csv(&path).unwrap();
        assert!((p.at(5.0) - 0.75e-3).abs() < 1e-15);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    // ---- defects --------------------------------------------------------------------------

    /// Dipped joint of total angle 2 alpha = 0.02 rad with 1 m ramps: depth a tan(alpha) =
    /// tan(0.01) m = 10.0003 mm; V shape: half depth at a/2, zero at +-a, slope +-tan(alpha).
    #[test]
    fn dipped_joint_closed_form() {
        let j = DippedJoint::from_total_angle(m(30.0), Q::si(0.02), m(1.0)).unwrap();
        let h = 0.01f64.tan();
        assert!((j.depth() - h).abs() < 1e-15);
        assert!((j.total_angle() - 0.02).abs() < 1e-15);
        let d = Defect::DippedJoint(j);
        assert!((d.at(30.0) - h).abs() < 1e-15);
        assert!((d.at(29.5) - h / 2.0).abs() < 1e-15 && (d.at(30.5) - h / 2.0).abs() < 1e-15);
        assert_eq!(d.at(29.0), 0.0);
        assert_eq!(d.at(31.2), 0.0);
        assert!((d.slope(29.7) - h).abs() < 1e-15);
        assert!((d.slope(30.3) + h).abs() < 1e-15);
        assert_eq!(d.slope(30.0), 0.0);
        assert_eq!(d.extent(), (29.0, 31.0));
        let k = DippedJoint::from_depth(m(30.0), m(h), m(1.0)).unwrap();
        assert!((k.total_angle() - 0.02).abs() < 1e-14);
        assert!(DippedJoint::from_total_angle(m(0.0), Q::si(-0.1), m(1.0)).is_err());
        assert!(DippedJoint::from_depth(m(0.0), m(0.01), m(0.0)).is_err());
    }

    /// Cosine dip and bump: peak at the centre, half at a quarter length, zero at the ends,
    /// steepest slope pi d / L at a quarter length; the bump is negative (upward).
    #[test]
    fn cosine_dip_and_bump_closed_form() {
        let dip = Defect::CosineDip(CosineDip::new(m(10.0), m(2.0), m(0.004)).unwrap());
        assert!((dip.at(10.0) - 0.004).abs() < 1e-15);
        assert!((dip.at(9.5) - 0.002).abs() < 1e-15);
        assert_eq!(dip.at(11.0), 0.0);
        assert!((dip.slope(9.5) - PI * 0.004 / 2.0).abs() < 1e-15);
        let bump = Defect::Bump(Bump::new(m(10.0), m(2.0), m(0.003)).unwrap());
        assert!((bump.at(10.0) + 0.003).abs() < 1e-15);
        assert!((bump.at(10.5) + 0.0015).abs() < 1e-15);
        assert!(bump.slope(9.5) < 0.0);
        let p = Profile {
            base: ProfileBase::Smooth,
            fade_in: None,
            defects: vec![dip, bump],
        };
        assert!((p.at(10.0) - 0.001).abs() < 1e-15);
        assert!(!p.is_smooth());
    }

    #[test]
    fn smooth_profile_is_exactly_zero() {
        let p = Profile::smooth();
        assert!(p.is_smooth());
        for x in [-1.0, 0.0, 3.7, 1e4] {
            assert_eq!(p.at(x).to_bits(), 0.0f64.to_bits());
            assert_eq!(p.slope(x), 0.0);
        }
    }

    /// The fade-in: zero up to its start, the base itself beyond its end, and `r` and `dr/dx`
    /// continuous in between, the slope checked against a central difference of `at`. With
    /// h = 1e-5 m the difference's truncation (h^2/6 times the third derivative, wavelengths
    /// of 1 m and more) and round-off (~1e-16 r / h) are both below 1e-9, far inside the
    /// bound of 1e-4 of the largest slope (~1e-3).
    #[test]
    fn the_fade_in_brings_the_profile_in_smoothly() {
        let base = RandomProfileSpec::new(class(6), 3, m(0.0), m(100.0))
            .generate()
            .unwrap();
        let unfaded = Profile {
            base: ProfileBase::Random(base),
            fade_in: None,
            defects: Vec::new(),
        };
        let fade = FadeIn::new(m(23.0), m(5.0)).unwrap();
        let faded = Profile {
            fade_in: Some(fade),
            ..unfaded.clone()
        };
        for x in [0.0, 10.0, 22.99, 23.0] {
            assert_eq!(faded.at(x), 0.0);
            assert_eq!(faded.slope(x), 0.0);
        }
        for x in [28.0, 28.01, 50.0, 99.0] {
            assert_eq!(faded.at(x), unfaded.at(x));
            assert_eq!(faded.slope(x), unfaded.slope(x));
        }
        let h = 1e-5;
        let slope_max = (0..=600)
            .map(|i| unfaded.slope(22.0 + 0.01 * i as f64).abs())
            .fold(0.0, f64::max);
        for i in 0..=700 {
            let x = 22.5 + 0.01 * i as f64 + 0.003;
            let fd = (faded.at(x + h) - faded.at(x - h)) / (2.0 * h);
            assert!(
                (fd - faded.slope(x)).abs() < 1e-4 * slope_max,
                "x = {x}: {fd:e} vs {:e}",
                faded.slope(x)
            );
        }
        // Half-way in, the weight is 1/2 with the largest slope, pi / (2 L).
        let (w, dw) = fade.weight(25.5);
        assert!((w - 0.5).abs() < 1e-15 && (dw - PI / 10.0).abs() < 1e-15);
        assert!(FadeIn::new(m(0.0), m(0.0)).is_err());
    }

    // ---- wheel flats ----------------------------------------------------------------------

    /// A 50 mm fresh flat on a 460 mm radius wheel: depth from the chord, R - sqrt(R^2 - L^2/4)
    /// = 0.67985 mm, which is the small-flat limit L^2 / (8R) = 0.6793 mm times
    /// (1 + L^2/(16 R^2) + ...) = 1 + 7.4e-4. (`L^2 / (16 R)` = 0.340 mm is half the chord's
    /// sagitta and does not describe a fresh flat.)
    #[test]
    fn fresh_flat_geometry() {
        let (r, l) = (0.46, 0.05);
        let f = WheelFlat::fresh(m(r), m(l), m(2.0)).unwrap();
        let sagitta = r - (r * r - l * l / 4.0).sqrt();
        assert!((f.depth() - sagitta).abs() < 1e-15);
        let small = l * l / (8.0 * r);
        let next_term = l * l / (16.0 * r * r);
        // The next term, 2 (L^2 / (16 R^2))^2 = 1.1e-6, bounds what is left.
        assert!(
            (f.depth() / small - 1.0 - next_term).abs() < 2e-6,
            "{}",
            f.depth() / small
        );
        eprintln!(
            "fresh flat L = 50 mm, R = 460 mm: d = {:.4} mm; L^2/(8R) = {:.4} mm; L^2/(16R) = {:.4} mm",
            f.depth() * 1e3,
            small * 1e3,
            l * l / (16.0 * r) * 1e3
        );
        // Peak at the flat centre, every turn; zero beyond the edges (rolled +-R phi).
        let c = f.circumference();
        let phi = (l / (2.0 * r)).asin();
        for turn in 0..3 {
            let s0 = 2.0 + turn as f64 * c;
            assert!((f.gap(s0) - f.depth()).abs() < 1e-12);
            assert!(f.gap(s0 + r * phi * 1.0001) == 0.0);
            assert!(f.gap(s0 - r * phi * 1.0001) == 0.0);
            assert!(f.gap(s0 + r * phi * 0.5) > 0.0);
        }
        assert_eq!(f.gap(2.0 + 0.5 * c), 0.0);
        // The envelope lies under the radial loss, and both peak at d.
        for t in [-0.8, -0.3, 0.0, 0.4, 0.9] {
            let th = t * phi;
            assert!(f.gap_at_angle(th) <= f.radial_deficit(th) * (1.0 + 1e-14));
        }
        assert!((f.radial_deficit(0.0) - f.depth()).abs() < 1e-15);
        // Slope -sign(theta) sin(phi - |theta|), against a central difference.
        let s = 2.0 + 0.3 * r * phi;
        let fd = (f.gap(s + 1e-7) - f.gap(s - 1e-7)) / 2e-7;
        assert!(
            (f.gap_slope(s) - fd).abs() < 1e-6,
            "{} vs {fd}",
            f.gap_slope(s)
        );
        assert!(WheelFlat::fresh(m(0.46), m(1.0), m(0.0)).is_err());
    }

    /// A rounded flat, 100 mm long and 1 mm deep: haversine, peak d at the centre, d/2 at a
    /// quarter length, zero at +-L/2, periodic with 2 pi R.
    #[test]
    fn rounded_flat_geometry() {
        let f = WheelFlat::rounded(m(0.46), m(0.1), m(0.001), m(0.0)).unwrap();
        let c = f.circumference();
        for s0 in [0.0, c, -2.0 * c] {
            assert!((f.gap(s0) - 0.001).abs() < 1e-12);
            assert!((f.gap(s0 + 0.025) - 0.0005).abs() < 1e-12);
            assert!(f.gap(s0 + 0.0501).abs() < 1e-15);
            assert!(f.gap(s0 - 0.0501).abs() < 1e-15);
        }
        let fd = (f.gap(0.01 + 1e-7) - f.gap(0.01 - 1e-7)) / 2e-7;
        assert!((f.gap_slope(0.01) - fd).abs() < 1e-6);
        assert!(WheelFlat::rounded(m(0.46), m(0.1), m(0.5), m(0.0)).is_err());
    }
}
