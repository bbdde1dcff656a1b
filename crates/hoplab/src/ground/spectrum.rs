//! Power spectral density by Welch's method (paper 2, Fig. 12): the signal is cut into segments
//! of `nseg` samples overlapping by half, each detrended by its mean and weighted by a Hann
//! window; the periodograms (FFT by `rustfft`) are averaged and scaled to a one-sided density,
//! so that the PSD integrates over frequency to the signal's variance (Parseval).

use crate::params::ParamError;
use rustfft::{num_complex::Complex, FftPlanner};

/// One-sided PSD estimate: frequencies [cycles per unit of the sampled variable] and densities.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    pub frequency: Vec<f64>,
    pub density: Vec<f64>,
}

/// Sampling of a terrain for its PSD (Fig. 12): every 0.01 leg lengths over 640 leg lengths (64
/// periods of the paper terrains), in segments of 2048 samples (20.48 leg lengths).
pub const TERRAIN_DX: f64 = 0.01;
pub const TERRAIN_SAMPLES: usize = 64_000;
pub const TERRAIN_SEGMENT: usize = 2048;

/// Welch's PSD of a terrain profile with the sampling above.
pub fn terrain_psd<T: crate::ground::Terrain>(terrain: &T) -> Result<Psd, ParamError> {
    let x: Vec<f64> = (0..TERRAIN_SAMPLES).map(|k| terrain.height(k as f64 * TERRAIN_DX)).collect();
    welch(&x, TERRAIN_DX, TERRAIN_SEGMENT)
}

/// Welch's PSD of `x` sampled every `dx`, with segments of `nseg` samples (50% overlap, Hann).
pub fn welch(x: &[f64], dx: f64, nseg: usize) -> Result<Psd, ParamError> {
    if nseg < 8 || x.len() < nseg {
        return Err(ParamError::new(
            "segment",
            nseg as f64,
            format!("Welch's method needs segments of at least 8 samples and a signal at least one segment long (got {} samples)", x.len()),
        ));
    }
    crate::params::positive("sampling step", dx)?;
    let window: Vec<f64> =
        (0..nseg).map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / nseg as f64).cos()).collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(nseg);
    let step = nseg / 2;
    let n_bins = nseg / 2 + 1;
    let mut acc = vec![0.0; n_bins];
    let mut segments = 0;
    let mut buf = vec![Complex::new(0.0, 0.0); nseg];
    let mut start = 0;
    while start + nseg <= x.len() {
        let seg = &x[start..start + nseg];
        let mean = seg.iter().sum::<f64>() / nseg as f64;
        for i in 0..nseg {
            buf[i] = Complex::new((seg[i] - mean) * window[i], 0.0);
        }
        fft.process(&mut buf);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += buf[k].norm_sqr();
        }
        segments += 1;
        start += step;
    }
    let fs = 1.0 / dx;
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (nseg.is_multiple_of(2) && k == n_bins - 1) { 1.0 } else { 2.0 };
            one_sided * a / (segments as f64 * fs * w2)
        })
        .collect();
    let frequency = (0..n_bins).map(|k| k as f64 * fs / nseg as f64).collect();
    Ok(Psd { frequency, density })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinusoid_peaks_at_its_frequency_and_integrates_to_its_variance() {
        let (dx, n) = (0.01, 1 << 15);
        let f0 = 3.125; // on a bin for nseg = 1024
        let amp = 0.2;
        let x: Vec<f64> = (0..n).map(|i| 1.5 + amp * (std::f64::consts::TAU * f0 * i as f64 * dx).sin()).collect();
        let p = welch(&x, dx, 1024).unwrap();
        let k = (0..p.density.len()).max_by(|&a, &b| p.density[a].total_cmp(&p.density[b])).unwrap();
        assert!((p.frequency[k] - f0).abs() < 1e-12);
        let df = p.frequency[1] - p.frequency[0];
        let power: f64 = p.density.iter().sum::<f64>() * df;
        let variance = amp * amp / 2.0;
        assert!((power - variance).abs() < 0.01 * variance, "{power} vs {variance}");
    }

    #[test]
    fn white_noise_is_flat_at_its_variance_over_the_band() {
        // A deterministic pseudo-random sequence (LCG) with variance 1/12.
        let mut s: u64 = 12345;
        let x: Vec<f64> = (0..1 << 16)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        let dx = 0.5;
        let p = welch(&x, dx, 256).unwrap();
        let expected = (1.0 / 12.0) * 2.0 * dx; // one-sided level: variance / (fs / 2)
        let mid: Vec<f64> = p.density[10..110].to_vec();
        let mean = mid.iter().sum::<f64>() / mid.len() as f64;
        assert!((mean - expected).abs() < 0.05 * expected, "{mean} vs {expected}");
    }

    #[test]
    fn rejects_short_signals() {
        assert!(welch(&[0.0; 10], 0.1, 64).is_err());
    }
}
