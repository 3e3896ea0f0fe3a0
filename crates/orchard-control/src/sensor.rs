//! The joint angle sensor (RDC501 class resistive rotary position sensor) and its ADC.
//!
//! One sensor per actuator, on the actuator's output (for the coupled index/ring swing, one
//! sensor on the shared swing). The potentiometer's output spans the ADC's full scale over its
//! effective electrical angle `range`, centred on the actuator zero; the reading is
//! `q(theta + offset + n)` with Gaussian noise `n ~ N(0, sigma^2)` (analogue, before the ADC),
//! saturated at `+-range / 2` and quantised to the nearest level of `LSB = range / 2^bits`
//! (levels at integer multiples of the LSB, so a true angle within `LSB / 2` of a level reads
//! as that level). Without noise the reading error is therefore at most `LSB / 2` (plus the
//! offset).
//!
//! **Oversampling**: one reading is the mean of `samples_per_reading` = `N` conversions, each
//! with its own noise sample and quantised on its own (what a controller does when it averages
//! several ADC conversions per control period). The noise of the mean is `sigma / sqrt(N)` for
//! the analogue part; the noise also dithers the quantisation, so the mean resolves angles
//! between the levels. `N = 1` is the plain reading above. Why it matters: a friction-held
//! joint of a position servo is nudged by every change of the reading (`Kp LSB / R`, 19 mA of
//! motor current per LSB with the shipped gains), and an unfiltered 0.1 deg noise walks held
//! joints through their friction band within seconds (docs/paper-notes.md, control defaults).

use rand_chacha::rand_core::RngCore;
use rand_chacha::ChaCha8Rng;

use crate::params::SensorParams;

/// A quantised, noisy angle sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct AngleSensor {
    half_range: f64,
    lsb: Option<f64>,
    noise_std: f64,
    offset: f64,
    samples: u32,
}

impl AngleSensor {
    /// A sensor from checked parameters.
    pub fn new(params: &SensorParams) -> AngleSensor {
        AngleSensor {
            half_range: 0.5 * params.electrical_range_rad,
            lsb: params
                .adc_bits
                .map(|b| params.electrical_range_rad / f64::from(1u32 << b)),
            noise_std: params.noise_std_rad,
            offset: params.offset_rad,
            samples: params.samples_per_reading.max(1),
        }
    }
    /// The quantisation step, rad (`None`: not quantised).
    pub fn lsb(&self) -> Option<f64> {
        self.lsb
    }
    /// The noise standard deviation, rad.
    pub fn noise_std(&self) -> f64 {
        self.noise_std
    }
    /// The offset, rad.
    pub fn offset(&self) -> f64 {
        self.offset
    }
    /// The ADC conversions averaged per reading.
    pub fn samples_per_reading(&self) -> u32 {
        self.samples
    }
    /// One conversion of the true angle `angle` (rad) with the standard normal sample `z`.
    pub fn read_with(&self, angle: f64, z: f64) -> f64 {
        let x = (angle + self.offset + self.noise_std * z).clamp(-self.half_range, self.half_range);
        match self.lsb {
            Some(lsb) => (x / lsb).round() * lsb,
            None => x,
        }
    }
    /// The reading of `angle`: the mean of [`AngleSensor::samples_per_reading`] conversions,
    /// drawing their noise from `rng` (no draw when noiseless: every conversion is then the
    /// same).
    pub fn read(&self, angle: f64, rng: &mut ChaCha8Rng) -> f64 {
        if self.noise_std <= 0.0 {
            return self.read_with(angle, 0.0);
        }
        if self.samples == 1 {
            return self.read_with(angle, standard_normal(rng));
        }
        // Both normals of each Box-Muller pair (independent), the last pair's second one
        // unused when N is odd.
        let mut sum = 0.0;
        let mut left = self.samples;
        while left > 0 {
            let (z1, z2) = standard_normal_pair(rng);
            sum += self.read_with(angle, z1);
            if left > 1 {
                sum += self.read_with(angle, z2);
            }
            left = left.saturating_sub(2);
        }
        sum / f64::from(self.samples)
    }
}

/// A standard normal sample (Box-Muller, one of the pair).
pub(crate) fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let (r, theta) = box_muller_polar(rng);
    r * theta.cos()
}

/// Two independent standard normal samples (both of a Box-Muller pair).
pub(crate) fn standard_normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let (r, theta) = box_muller_polar(rng);
    let (s, c) = theta.sin_cos();
    (r * c, r * s)
}

fn box_muller_polar(rng: &mut ChaCha8Rng) -> (f64, f64) {
    // Uniform in (0, 1]: 53 random bits.
    let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64);
    let u2 = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    ((-2.0 * u1.ln()).sqrt(), std::f64::consts::TAU * u2)
}
