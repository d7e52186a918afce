//! The right-hand side as an importer's integrator sees it (FMI Model
//! Exchange), and its exact Jacobian.
//!
//! Under Co-Simulation the FMU's own integrator re-normalizes the quaternion
//! after every substep. Under Model Exchange the importer integrates the 16
//! states and nothing keeps `|q| = 1`, so here
//!
//! - everything is computed from the normalized `q̂ = q/|q|` (no output and
//!   no force depends on `|q|`), and
//! - `q̇ = ½ Q(q̂) ω + λ (1 − |q|²) q`: the first term is orthogonal to q
//!   and leaves the norm alone, the second pulls a drifting norm back to 1
//!   ([`quaternion_norm_restoring`]).
//!
//! [`Vehicle::linearize`] differentiates exactly that right-hand side and the
//! outputs, term by term with the Jacobians next to each term's function
//! (chain rule through `q̂`), never by finite differences.

use super::added_mass::coriolis_a_forces_jacobian;
use super::damping::damping_forces_jacobian;
use super::external::{point_force_about_co_jacobian, point_velocity_body};
use super::kinematics::{
    normalization_jacobian, pitch_gradient, quaternion_norm_restoring,
    quaternion_norm_restoring_jacobian, quaternion_rate_jacobian_omega, quaternion_rate_jacobian_q,
    roll_gradient, rotate_jacobian, rotate_to_body_jacobian, rotation_from_quaternion,
    yaw_gradient,
};
use super::restoring::restoring_forces_jacobian;
use super::rigid_body::coriolis_rb_forces_jacobian;
use super::skew;
use super::vehicle::{HeldInputs, StateVector, Vehicle, NU, POS, QUAT, STATE_LEN, THRUST};
use nalgebra::{Matrix3, Matrix4, Matrix6, SMatrix, Vector3, Vector4, Vector6};

/// Number of inputs: `u1, u2, u3, current_n, current_e, current_d`, the NED
/// force `F_ext_n, F_ext_e, F_ext_d` and the body generalized force
/// `X_ext … N_ext`.
pub const INPUT_LEN: usize = 15;
/// Number of outputs: `x, y, z, φ, θ, ψ, u, v, w, p, q, r, T1, T2, T3`, then
/// the calculated ones `u_dot … r_dot`, `x_dot, y_dot, z_dot`,
/// `att_n, att_e, att_d`, `att_vn, att_ve, att_vd`.
pub const OUTPUT_LEN: usize = 30;

/// Offset of the Euler angles among the outputs.
const EULER_OUT: usize = 3;
/// Offset of ν among the outputs.
const NU_OUT: usize = 6;
/// Offset of the delivered thrusts among the outputs.
const THRUST_OUT: usize = 12;
/// Offset of the body accelerations among the outputs.
const ACCELERATION_OUT: usize = 15;
/// Offset of the NED velocity of CO among the outputs.
const NED_VELOCITY_OUT: usize = 21;
/// Offset of the attachment point's NED position among the outputs.
const ATTACHMENT_OUT: usize = 24;
/// Offset of the attachment point's NED velocity among the outputs.
const ATTACHMENT_VELOCITY_OUT: usize = 27;
/// Offset of the current among the inputs.
const CURRENT_IN: usize = 3;
/// Offset of the NED external force among the inputs.
const EXTERNAL_NED_IN: usize = 6;
/// Offset of the body external generalized force among the inputs.
const EXTERNAL_BODY_IN: usize = 9;

/// The linearization `δẋ = A δx + B δu`, `δy = C δx + D δu` at one point
/// (states in [`StateVector`] order, inputs and outputs as
/// [`INPUT_LEN`]/[`OUTPUT_LEN`] list them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization {
    /// `∂ẋ/∂x` (16×16).
    pub a: SMatrix<f64, STATE_LEN, STATE_LEN>,
    /// `∂ẋ/∂u` (16×15).
    pub b: SMatrix<f64, STATE_LEN, INPUT_LEN>,
    /// `∂y/∂x` (30×16).
    pub c: SMatrix<f64, OUTPUT_LEN, STATE_LEN>,
    /// `∂y/∂u` (30×15).
    pub d: SMatrix<f64, OUTPUT_LEN, INPUT_LEN>,
}

/// The state with its quaternion scaled to unit norm (a zero quaternion,
/// which the FMI layer refuses, would give NaN).
pub fn normalized(x: &StateVector) -> StateVector {
    let mut y = *x;
    let norm = y.fixed_rows::<4>(QUAT).norm();
    y.fixed_rows_mut::<4>(QUAT).unscale_mut(norm);
    y
}

impl Vehicle {
    /// The Model Exchange right-hand side: [`Vehicle::derivative`] at the
    /// normalized state, plus the norm-stabilizing term in q̇.
    pub fn derivative_model_exchange(&self, x: &StateVector, held: &HeldInputs) -> StateVector {
        let mut dx = self.derivative(&normalized(x), held);
        let q: Vector4<f64> = x.fixed_rows::<4>(QUAT).into_owned();
        let mut rate = dx.fixed_rows_mut::<4>(QUAT);
        rate += quaternion_norm_restoring(&q);
        dx
    }

    /// The exact Jacobians of [`Vehicle::derivative_model_exchange`] and of
    /// the outputs (computed from `q̂`) at state `x`, voltages `voltages`
    /// and the inputs `held` made of them: the three blocks of
    /// [`Vehicle::linearize_block`] in order.
    pub fn linearize(
        &self,
        x: &StateVector,
        voltages: [f64; 3],
        held: &HeldInputs,
    ) -> Linearization {
        let mut lin = Linearization {
            a: SMatrix::zeros(),
            b: SMatrix::zeros(),
            c: SMatrix::zeros(),
            d: SMatrix::zeros(),
        };
        for block in [Block::States, Block::Inputs, Block::Outputs] {
            self.linearize_block(x, voltages, held, block, &mut lin);
        }
        lin
    }

    /// Writes one block of [`Vehicle::linearize`] into `lin` in place (every
    /// entry of it; nothing else): `A` ([`Block::States`]), `B`
    /// ([`Block::Inputs`]) or `C` and `D` ([`Block::Outputs`], which copies
    /// rows of `A` and `B`: those must be written first). An importer's
    /// state Jacobian needs `A` alone.
    pub fn linearize_block(
        &self,
        x: &StateVector,
        voltages: [f64; 3],
        held: &HeldInputs,
        block: Block,
        lin: &mut Linearization,
    ) {
        let pt = Point::of(x, held);
        match block {
            Block::States => self.state_jacobian(&pt, held, &mut lin.a),
            Block::Inputs => self.input_jacobian(&pt, voltages, &mut lin.b),
            Block::Outputs => self.output_jacobians(&pt, voltages, lin),
        }
    }

    /// `∂F/∂ν_r` of `F = τ − C_RB ν_r − C_A ν_r − D ν_r − g`.
    fn forces_jacobian_nu_r(&self, nu_r: &Vector6<f64>) -> Matrix6<f64> {
        -(coriolis_rb_forces_jacobian(self.parameters().m, &self.r_g, &self.inertia_co, nu_r)
            + coriolis_a_forces_jacobian(&self.mass_a, nu_r)
            + Matrix6::from_diagonal(&damping_forces_jacobian(
                &self.damping_linear,
                &self.damping_quadratic,
                nu_r,
            )))
    }

    /// `A = ∂ẋ/∂x`.
    fn state_jacobian(
        &self,
        pt: &Point,
        held: &HeldInputs,
        a: &mut SMatrix<f64, STATE_LEN, STATE_LEN>,
    ) {
        let (q, chain, q_hat, rot) = (&pt.q, &pt.chain, &pt.q_hat, &pt.rot);
        let d_forces_d_nu_r = self.forces_jacobian_nu_r(&pt.nu_r);
        let d_forces_d_v_r = d_forces_d_nu_r.fixed_columns::<3>(0).into_owned();
        // The current in the body frame and the down direction, through q̂.
        let d_current_d_q = rotate_to_body_jacobian(q_hat, &held.current_ned) * chain;
        let d_down_d_q = rotate_to_body_jacobian(q_hat, &Vector3::z()) * chain;
        let d_forces_d_q = -(d_forces_d_v_r * d_current_d_q)
            - restoring_forces_jacobian(self.weight, self.buoyancy, &self.r_g, &self.r_b)
                * d_down_d_q;
        // The current-rate term ν̇₁ += −ω × Rᵀv_c.
        let s_omega = skew(&pt.omega);

        a.fill(0.0);
        // ṗ = R(q̂) v
        a.fixed_view_mut::<3, 4>(POS, QUAT)
            .copy_from(&(rotate_jacobian(q_hat, &pt.v) * chain));
        a.fixed_view_mut::<3, 3>(POS, NU).copy_from(rot);
        // q̇ = ½ Q(q̂) ω + λ (1 − |q|²) q
        a.fixed_view_mut::<4, 4>(QUAT, QUAT).copy_from(
            &(quaternion_rate_jacobian_q(&pt.omega) * chain
                + quaternion_norm_restoring_jacobian(q)),
        );
        a.fixed_view_mut::<4, 3>(QUAT, NU + 3)
            .copy_from(&quaternion_rate_jacobian_omega(q_hat));
        // ν̇ = M⁻¹ F + [−ω × Rᵀ v_c ; 0]
        let mut nu_dot_q = self.mass_inv * d_forces_d_q;
        let mut current_rate_q = nu_dot_q.fixed_rows_mut::<3>(0);
        current_rate_q -= s_omega * d_current_d_q;
        a.fixed_view_mut::<6, 4>(NU, QUAT).copy_from(&nu_dot_q);
        let mut nu_dot_nu = self.mass_inv * d_forces_d_nu_r;
        let mut current_rate_omega = nu_dot_nu.fixed_view_mut::<3, 3>(0, 3);
        current_rate_omega += skew(&pt.current_body);
        a.fixed_view_mut::<6, 6>(NU, NU).copy_from(&nu_dot_nu);

        for (i, t) in self.thrusters().iter().enumerate() {
            if t.has_lag() {
                // Ṫ = (T_ss(u) − T)/tau; the thrust is the lag state.
                let column = self.mass_inv * self.allocation.column(i);
                a.fixed_view_mut::<6, 1>(NU, THRUST + i).copy_from(&column);
                a[(THRUST + i, THRUST + i)] = -1.0 / t.tau;
            }
        }

        // τ_ext = [I; S(r_att)] Rᵀ f_n + τ_body
        if let Some(ext) = &held.external {
            let point = point_force_about_co_jacobian(self.attachment_point());
            let d_force_d_q = rotate_to_body_jacobian(q_hat, &ext.ned) * chain;
            let mut nu_dot_q = a.fixed_view_mut::<6, 4>(NU, QUAT);
            nu_dot_q += self.mass_inv * point * d_force_d_q;
        }
    }

    /// The slope `dT_ss/du` of each thruster at its voltage.
    fn thrust_slopes(&self, voltages: [f64; 3]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| {
            self.thrusters()
                .get(i)
                .map_or(0.0, |t| t.steady_thrust_slope(voltages[i]))
        })
    }

    /// `B = ∂ẋ/∂u`.
    fn input_jacobian(
        &self,
        pt: &Point,
        voltages: [f64; 3],
        b: &mut SMatrix<f64, STATE_LEN, INPUT_LEN>,
    ) {
        let rot = &pt.rot;
        let d_forces_d_v_r = self
            .forces_jacobian_nu_r(&pt.nu_r)
            .fixed_columns::<3>(0)
            .into_owned();
        let s_omega = skew(&pt.omega);
        let slopes = self.thrust_slopes(voltages);

        b.fill(0.0);
        let mut nu_dot_current = self.mass_inv * (-(d_forces_d_v_r * rot.transpose()));
        let mut current_rate_current = nu_dot_current.fixed_rows_mut::<3>(0);
        current_rate_current -= s_omega * rot.transpose();
        b.fixed_view_mut::<6, 3>(NU, CURRENT_IN)
            .copy_from(&nu_dot_current);

        for (i, t) in self.thrusters().iter().enumerate() {
            if t.has_lag() {
                b[(THRUST + i, i)] = slopes[i] / t.tau;
            } else {
                // The thrust is T_ss(u) itself; the frozen lag state has Ṫ = 0.
                let column = self.mass_inv * self.allocation.column(i);
                b.fixed_view_mut::<6, 1>(NU, i)
                    .copy_from(&(column * slopes[i]));
            }
        }

        let point = point_force_about_co_jacobian(self.attachment_point());
        b.fixed_view_mut::<6, 3>(NU, EXTERNAL_NED_IN)
            .copy_from(&(self.mass_inv * point * rot.transpose()));
        b.fixed_view_mut::<6, 6>(NU, EXTERNAL_BODY_IN)
            .copy_from(&self.mass_inv);
    }

    /// `C = ∂y/∂x` and `D = ∂y/∂u` (reading the rows of `lin.a`, `lin.b`).
    fn output_jacobians(&self, pt: &Point, voltages: [f64; 3], lin: &mut Linearization) {
        let (chain, q_hat, rot) = (&pt.chain, &pt.q_hat, &pt.rot);
        let slopes = self.thrust_slopes(voltages);
        let Linearization { a, b, c, d } = lin;
        c.fill(0.0);
        d.fill(0.0);
        for (i, t) in self.thrusters().iter().enumerate() {
            if t.has_lag() {
                c[(THRUST_OUT + i, THRUST + i)] = 1.0;
            } else {
                d[(THRUST_OUT + i, i)] = slopes[i];
            }
        }

        // Outputs: the position and ν are states; the angles come from q̂.
        for k in 0..3 {
            c[(k, POS + k)] = 1.0;
        }
        for k in 0..6 {
            c[(NU_OUT + k, NU + k)] = 1.0;
        }
        for (k, gradient) in [
            roll_gradient(q_hat),
            pitch_gradient(q_hat),
            yaw_gradient(q_hat),
        ]
        .iter()
        .enumerate()
        {
            c.fixed_view_mut::<1, 4>(EULER_OUT + k, QUAT)
                .copy_from(&(gradient * chain));
        }
        // The body accelerations are the ν rows of the right-hand side, the
        // NED velocity of CO its position rows.
        c.fixed_view_mut::<6, STATE_LEN>(ACCELERATION_OUT, 0)
            .copy_from(&a.fixed_rows::<6>(NU));
        d.fixed_view_mut::<6, INPUT_LEN>(ACCELERATION_OUT, 0)
            .copy_from(&b.fixed_rows::<6>(NU));
        c.fixed_view_mut::<3, STATE_LEN>(NED_VELOCITY_OUT, 0)
            .copy_from(&a.fixed_rows::<3>(POS));
        // p + R r_att and R (v + ω × r_att)
        let r_att = self.attachment_point();
        c.fixed_view_mut::<3, 3>(ATTACHMENT_OUT, POS)
            .copy_from(&Matrix3::identity());
        c.fixed_view_mut::<3, 4>(ATTACHMENT_OUT, QUAT)
            .copy_from(&(rotate_jacobian(q_hat, r_att) * chain));
        c.fixed_view_mut::<3, 4>(ATTACHMENT_VELOCITY_OUT, QUAT)
            .copy_from(
                &(rotate_jacobian(q_hat, &point_velocity_body(&pt.v, &pt.omega, r_att)) * chain),
            );
        c.fixed_view_mut::<3, 3>(ATTACHMENT_VELOCITY_OUT, NU)
            .copy_from(rot);
        c.fixed_view_mut::<3, 3>(ATTACHMENT_VELOCITY_OUT, NU + 3)
            .copy_from(&(-(rot * skew(r_att))));
    }
}

/// A block of the [`Linearization`], as [`Vehicle::linearize_block`]
/// computes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// `A = ∂ẋ/∂x`.
    States,
    /// `B = ∂ẋ/∂u`.
    Inputs,
    /// `C = ∂y/∂x` and `D = ∂y/∂u` (copies rows of `A` and `B`).
    Outputs,
}

/// What every block of the linearization at one point starts from.
struct Point {
    /// The quaternion state `q` (not normalized).
    q: Vector4<f64>,
    /// `∂q̂/∂q`.
    chain: Matrix4<f64>,
    /// `q̂ = q/|q|`.
    q_hat: Vector4<f64>,
    /// `R(q̂)`.
    rot: Matrix3<f64>,
    /// `ν₁ = (u, v, w)`.
    v: Vector3<f64>,
    /// `ω = (p, q, r)`.
    omega: Vector3<f64>,
    /// `Rᵀ v_c`.
    current_body: Vector3<f64>,
    /// `ν_r = ν − [Rᵀ v_c; 0]`.
    nu_r: Vector6<f64>,
}

impl Point {
    fn of(x: &StateVector, held: &HeldInputs) -> Point {
        let q: Vector4<f64> = x.fixed_rows::<4>(QUAT).into_owned();
        let chain = normalization_jacobian(&q);
        let q_hat = q / q.norm();
        let rot = rotation_from_quaternion(&q_hat);
        let nu: Vector6<f64> = x.fixed_rows::<6>(NU).into_owned();
        let v = Vector3::new(nu[0], nu[1], nu[2]);
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        let current_body = rot.transpose() * held.current_ned;
        let mut nu_r = nu;
        nu_r.fixed_rows_mut::<3>(0).copy_from(&(v - current_body));
        Point {
            q,
            chain,
            q_hat,
            rot,
            v,
            omega,
            current_body,
            nu_r,
        }
    }
}
