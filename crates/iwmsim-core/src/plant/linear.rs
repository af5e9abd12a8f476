//! The vertical structure of a half car or a full vehicle, linearised with every tire on the
//! ground and the speed held: `M q̈ + C q̇ + K q = Σ_c e_c (k_t,c + s c_t,c) z_r,c` (docs/MODEL.md
//! §12, "A vehicle's modes").
//!
//! The coordinates `q` are the body's heave `z_b` (of the sprung mass's centre of mass), its
//! pitch `pitch` (nose up) and its roll `roll` (left side up), each only where the body has it
//! and it is not locked, then each corner's bodies below its mount in the corner's order (the
//! traditional structure's `z_sa`, `z_wa`; the DVAS's `z_s1`, `z_s`, `z_r`), named with the
//! corner's suffix (`z_wa_fl`). A corner's mount moves by `z_b + x_c θ + y_c φ`
//! ([`crate::plant::Body::mount`]), so the corner's own mass, stiffness and damping matrices
//! ([`LinearModel`]) enter through the map `T_c` from `q` to the corner's bodies, whose first
//! row is that lever: `K = Σ_c T_cᵀ K_c T_c` (and C alike), the corner's first body's mass left
//! out; the body's heave, pitch and roll carry the sprung mass `m_b`, `I_y` and `I_x`. An
//! anti-roll bar of stiffness `k_bar` on the difference of its two corners' suspension
//! deflections `d_c = z_mount,c − z_upper,c` adds `k_bar w wᵀ`, `w = ∂(d_l − d_r)/∂q`.
//!
//! The plant's rates at a held speed are linear in these coordinates while every tire is on the
//! ground and the machines exert no force (the UEMF enters, linearised, as a negative stiffness
//! across each corner's bearing, [`LinearModel::with_uemf_stiffness`]): the longitudinal and
//! lateral motion then neither drive nor feel the vertical one, so the model is exact there
//! (tested against the plant's derivative).

use super::Body;
use crate::suspension::LinearModel;

/// Where one corner sits in a [`VehicleLinearModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinearCorner {
    /// The mount's vertical displacement per unit of each coordinate: 1 for the heave, x_c for
    /// the pitch, y_c for the roll \[m/m, m/rad\], 0 for the corners' bodies.
    pub mount: Vec<f64>,
    /// The coordinate of each of the corner's bodies below its mount, in the corner's
    /// [`LinearModel`] order from its second body.
    pub bodies: Vec<usize>,
    /// The coordinate the tire acts on.
    pub tire: usize,
    /// k_t — tire stiffness \[N/m\], the road input's gain.
    pub k_t: f64,
    /// c_t — tire damping \[N·s/m\], the road velocity's gain.
    pub c_t: f64,
    /// The coordinate of the body below the suspension spring: the deflection is the mount's
    /// displacement minus it.
    pub rattle: usize,
    /// The stator's coordinate.
    pub stator: usize,
    /// The rotor's coordinate.
    pub rotor: usize,
}

/// A vehicle's vertical structure, linearised (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleLinearModel {
    /// The coordinates' names, in order.
    pub dofs: Vec<&'static str>,
    /// How many of them are the body's (heave, and pitch and roll where free).
    pub body_dofs: usize,
    /// The diagonal of M \[kg, kg·m²\].
    pub m: Vec<f64>,
    /// C \[N·s/m, N·m·s/rad, N·s/rad\] (symmetric).
    pub c: Vec<Vec<f64>>,
    /// K \[N/m, N·m/rad, N/rad\] (symmetric).
    pub k: Vec<Vec<f64>>,
    /// The corners, in the plant's order.
    pub corners: Vec<LinearCorner>,
}

impl VehicleLinearModel {
    /// The linear model of `body` over corners whose structures, linearised, are `corners` (in
    /// the plant's order; a corner's UEMF stiffness, if any, already in its model); corner `c`'s
    /// coordinates are named with `suffixes[c]`.
    ///
    /// # Panics
    /// Unless `corners` and `suffixes` have one entry per mount of a body with axles.
    pub fn new(body: &Body, corners: &[LinearModel], suffixes: &[&str]) -> Self {
        let pitch = body.pitch().expect("a vehicle's body has axles");
        let mounts = pitch.mounts();
        assert!(mounts.len() == corners.len() && suffixes.len() == corners.len(), "one model and one suffix per corner");
        let plane = body.plane();
        let pitches = !pitch.locked();
        let rolls = plane.is_some_and(|p| !p.lock_roll);
        let mut dofs = vec!["z_b"];
        let mut m = vec![body.sprung_mass()];
        if pitches {
            dofs.push("pitch");
            m.push(pitch.inertia());
        }
        if let Some(p) = plane.filter(|_| rolls) {
            dofs.push("roll");
            m.push(p.roll_inertia);
        }
        let body_dofs = dofs.len();
        let mut at = body_dofs;
        let mut linear = Vec::with_capacity(corners.len());
        for ((lm, mount), suffix) in corners.iter().zip(mounts).zip(suffixes) {
            let bodies: Vec<usize> = (at..at + lm.bodies() - 1).collect();
            at += bodies.len();
            for j in 1..lm.bodies() {
                dofs.push(super::intern(lm.dofs[j], suffix));
                m.push(lm.m[j]);
            }
            let mut lever = vec![1.0];
            if pitches {
                lever.push(mount.x);
            }
            if rolls {
                lever.push(mount.y);
            }
            let of = |b: usize| bodies[b - 1];
            linear.push(LinearCorner {
                mount: lever,
                tire: of(lm.tire_body),
                k_t: lm.k_t,
                c_t: lm.c_t,
                rattle: of(lm.rattle_body),
                stator: of(lm.stator_body),
                rotor: of(lm.rotor_body),
                bodies,
            });
        }
        let n = dofs.len();
        let (mut c, mut k) = (vec![vec![0.0; n]; n], vec![vec![0.0; n]; n]);
        for (lm, corner) in corners.iter().zip(&linear) {
            // T_c's row j as a sparse list of (coordinate, weight).
            let row = |j: usize| -> Vec<(usize, f64)> {
                if j == 0 { corner.mount.iter().copied().enumerate().collect() } else { vec![(corner.bodies[j - 1], 1.0)] }
            };
            for i in 0..lm.bodies() {
                for j in 0..lm.bodies() {
                    for (a, wa) in row(i) {
                        for (b, wb) in row(j) {
                            k[a][b] += wa * lm.k[i][j] * wb;
                            c[a][b] += wa * lm.c[i][j] * wb;
                        }
                    }
                }
            }
        }
        for bar in plane.map_or(&[][..], |p| &p.bars[..]) {
            let mut w = vec![0.0; n];
            for (corner, sign) in [(&linear[bar.left], 1.0), (&linear[bar.right], -1.0)] {
                for (i, x) in corner.mount.iter().enumerate() {
                    w[i] += sign * x;
                }
                w[corner.rattle] -= sign;
            }
            for a in 0..n {
                for b in 0..n {
                    k[a][b] += bar.stiffness * w[a] * w[b];
                }
            }
        }
        // The sums above meet each pair of coordinates in two orders: make the symmetry exact.
        for a in 0..n {
            for b in 0..a {
                for x in [&mut k, &mut c] {
                    let mean = 0.5 * (x[a][b] + x[b][a]);
                    (x[a][b], x[b][a]) = (mean, mean);
                }
            }
        }
        Self { dofs, body_dofs, m, c, k, corners: linear }
    }

    /// The number of coordinates.
    pub fn len(&self) -> usize {
        self.dofs.len()
    }

    /// Whether the model has no coordinates (never: the body heaves).
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }
}
