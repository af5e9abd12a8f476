//! `iwmsim tire FILE.tir`: a Magic Formula tyre's characteristics. The pure-slip peaks at three
//! loads (half, one and one and a half times FNOMIN, kept inside the file's load range), with
//! the relaxation lengths σ_κ and σ_α there where the file gives them, and four charts with
//! their CSV:
//! - F_x(κ) at the three loads;
//! - F_y(α) at the three loads;
//! - the combined-slip friction ellipse at FNOMIN: F_y against F_x over κ ∈ \[−1, 1\] at α = 1,
//!   2, 4 and 8°;
//! - M_z(α) at the three loads (its values are in `fy_alpha.csv`, beside F_y).
//!
//! Each is upright, at the file's pressure and its measurement speed LONGVL.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::tire::mf::{MagicFormula, MfInput, MfPeak};
use serde_json::json;

use crate::error::Result;
use crate::plot::{Chart, Legend, Series, render};
use crate::tir::{TireFile, read_tir};
use crate::write::write_atomic;
use iwmsim_core::tire::relaxation::{file_lateral_length, file_longitudinal_length};

/// The peaks at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPeaks {
    /// F_z \[N\].
    pub f_z: f64,
    /// The braking peak of |F_x0|/F_z and its κ (negative).
    pub braking: MfPeak,
    /// The driving peak and its κ.
    pub driving: MfPeak,
    /// The peak of |F_y0|/F_z and its α \[rad\].
    pub lateral: MfPeak,
    /// σ_κ, the longitudinal relaxation length \[m\], where the file gives one
    /// ([`iwmsim_core::tire::relaxation::file_longitudinal_length`]).
    pub sigma_kappa: Option<f64>,
    /// σ_α, the lateral relaxation length \[m\], where the file gives one.
    pub sigma_alpha: Option<f64>,
}

/// A tyre file's report (module docs).
#[derive(Debug, Clone)]
pub struct TireReport {
    /// The file, read.
    pub file: TireFile,
    /// The peaks at each of the three loads.
    pub peaks: Vec<LoadPeaks>,
}

/// The three loads of the report: 0.5, 1 and 1.5 × FNOMIN, each inside \[FZMIN, FZMAX\].
pub fn report_loads(tire: &MagicFormula) -> [f64; 3] {
    let c = &tire.c;
    [0.5, 1.0, 1.5].map(|k| (k * c.FNOMIN).clamp(c.FZMIN.max(1.0), c.FZMAX))
}

/// Reads `path` and finds the peaks (module docs).
pub fn tire_report(path: &Path) -> Result<TireReport> {
    let file = read_tir(path)?;
    let t = &file.tire;
    let peaks = report_loads(t)
        .iter()
        .map(|&f_z| LoadPeaks {
            f_z,
            braking: t.peak_longitudinal(f_z, false),
            driving: t.peak_longitudinal(f_z, true),
            lateral: t.peak_lateral(f_z),
            sigma_kappa: file_longitudinal_length(t, f_z),
            sigma_alpha: file_lateral_length(t, f_z),
        })
        .collect();
    Ok(TireReport { file, peaks })
}

impl TireReport {
    /// What the report depends on, for its folder's manifest: the file and its coefficients.
    pub fn inputs(&self) -> serde_json::Value {
        json!({ "file": self.file.file, "tire": self.file.tire })
    }

    /// The default folder: `out/tire-<file stem>`.
    pub fn default_out(&self) -> PathBuf {
        let stem = Path::new(&self.file.file).file_stem().map_or("tyre".into(), |s| s.to_string_lossy().into_owned());
        Path::new("out").join(format!("tire-{stem}"))
    }

    /// The report as JSON: the file, its version, the peaks, the defaulted keys and the
    /// reader's warnings.
    pub fn to_json(&self) -> serde_json::Value {
        let peaks: Vec<_> = self
            .peaks
            .iter()
            .map(|p| {
                json!({
                    "f_z_n": p.f_z,
                    "mu_x_braking": p.braking.mu, "kappa_braking": p.braking.slip,
                    "mu_x_driving": p.driving.mu, "kappa_driving": p.driving.slip,
                    "mu_y": p.lateral.mu, "alpha_rad": p.lateral.slip,
                    "sigma_kappa_m": p.sigma_kappa, "sigma_alpha_m": p.sigma_alpha,
                })
            })
            .collect();
        json!({
            "file": self.file.file,
            "version": self.file.tire.version.as_str(),
            "fnomin_n": self.file.tire.c.FNOMIN,
            "unloaded_radius_m": self.file.tire.c.UNLOADED_RADIUS,
            "peaks": peaks,
            "defaulted": self.file.defaulted,
            "warnings": self.file.warnings,
        })
    }

    /// Writes `report.json`, the curves' CSV (three files) and four charts (SVG, PNG, PDF) into `out` under
    /// the folder policy ([`crate::folder`]); returns the files written.
    pub fn write(&self, out: &Path, force: bool) -> Result<Vec<PathBuf>> {
        crate::folder::claim(out, "tire", &self.inputs(), force)?;
        let t = &self.file.tire;
        let loads = report_loads(t);
        let eval = |input: MfInput| t.evaluate(&input);
        let kappas: Vec<f64> = (0..=400).map(|i| -1.0 + i as f64 / 200.0).collect();
        let alphas_deg: Vec<f64> = (0..=300).map(|i| -15.0 + i as f64 / 10.0).collect();
        let label = |f_z: f64| format!("F_z = {} N", crate::number::sig(f_z, 4));
        let mut files = vec![out.join("report.json")];
        write_atomic(&out.join("report.json"), (serde_json::to_string_pretty(&self.to_json()).unwrap_or_default() + "\n").as_bytes())?;

        let mut charts = Vec::new();
        // F_x(κ) and F_y(α), M_z(α): one column per load.
        let mut fx_csv = String::from("kappa [-]");
        let mut fy_csv = String::from("alpha [deg]");
        for f_z in loads {
            let _ = write!(fx_csv, ",f_x at {f_z} N [N]");
            let _ = write!(fy_csv, ",f_y at {f_z} N [N],m_z at {f_z} N [N*m]");
        }
        let (mut fx, mut fy, mut mz) = (vec![Vec::new(); 3], vec![Vec::new(); 3], vec![Vec::new(); 3]);
        for &k in &kappas {
            fx_csv.push('\n');
            let _ = write!(fx_csv, "{k}");
            for (i, &f_z) in loads.iter().enumerate() {
                let o = eval(MfInput::longitudinal(t, k, f_z));
                fx[i].push((k, o.f_x));
                let _ = write!(fx_csv, ",{}", o.f_x);
            }
        }
        for &a in &alphas_deg {
            fy_csv.push('\n');
            let _ = write!(fy_csv, "{a}");
            for (i, &f_z) in loads.iter().enumerate() {
                let o = eval(MfInput::lateral(t, a.to_radians(), f_z));
                fy[i].push((a, o.f_y));
                mz[i].push((a, o.m_z));
                let _ = write!(fy_csv, ",{},{}", o.f_y, o.m_z);
            }
        }
        let series = |curves: Vec<Vec<(f64, f64)>>| curves.into_iter().zip(loads).map(|(p, f_z)| Series::new(label(f_z), p)).collect();
        fx_csv.push('\n');
        fy_csv.push('\n');
        charts.push((
            "fx_kappa",
            Some(fx_csv),
            Chart::new("Longitudinal force, pure slip", "slip ratio kappa [-]", "F_x [N]", series(fx)).legend(Legend::LowerRight),
        ));
        // F_y and M_z of the same points share fy_alpha.csv.
        charts.push(("fy_alpha", Some(fy_csv), Chart::new("Lateral force, pure slip", "slip angle alpha [deg]", "F_y [N]", series(fy))));
        charts.push(("mz_alpha", None, Chart::new("Aligning moment, pure slip", "slip angle alpha [deg]", "M_z [N*m]", series(mz))));

        // The friction ellipse at FNOMIN.
        let f_z = t.c.FNOMIN;
        let mut csv = String::from("alpha [deg],kappa [-],f_x [N],f_y [N]\n");
        let mut ellipse = Vec::new();
        for a_deg in [1.0, 2.0, 4.0, 8.0] {
            let points: Vec<(f64, f64)> = kappas
                .iter()
                .map(|&k| {
                    let o = eval(MfInput { kappa: k, alpha: f64::to_radians(a_deg), ..MfInput::longitudinal(t, k, f_z) });
                    let _ = writeln!(csv, "{a_deg},{k},{},{}", o.f_x, o.f_y);
                    (o.f_x, o.f_y)
                })
                .collect();
            ellipse.push(Series::new(format!("alpha = {a_deg} deg"), points));
        }
        charts.push((
            "friction_ellipse",
            Some(csv),
            Chart::new(format!("Combined slip at F_z = {} N", crate::number::sig(f_z, 4)), "F_x [N]", "F_y [N]", ellipse),
        ));

        for (stem, csv, chart) in charts {
            if let Some(csv) = csv {
                let path = out.join(format!("{stem}.csv"));
                write_atomic(&path, csv.as_bytes())?;
                files.push(path);
            }
            for name in render(&chart, &out.join(stem))? {
                files.push(out.join(name));
            }
        }
        Ok(files)
    }
}
