//! The composition root of a scenario: the models, the plant with its wrappers, the sensor
//! chain and the law, built from the validated fields of a [`Scenario`]. Every run of a
//! scenario ([`Scenario::run`], a sweep's, the differentiated runs of
//! [`Scenario::sensitivity`]) and its validation ([`Scenario::from_toml`]) builds them here.

use super::{ControllerKind, EstimatorKind, LaterClock, Scenario};
use crate::SimError;
use crate::feedback::{Estimated, MeasurementSensor};
use crate::sensor::{
    Delay, EncoderQuantization, GaussianNoise, ModalTruncation, Sensor, SensorChain,
};
use flexarm_control::{
    Controller, JointInversion, Pd, PdFeedforward, PointInversion, StableInversion, StableOptions,
};
use flexarm_dynamics::modes::ModeShapes;
use flexarm_dynamics::wrappers::{FirstOrderActuator, HubFriction, TorqueSaturation};
use flexarm_dynamics::{FlexibleArm, Plant, Scalar};
use flexarm_estimate::{
    Ekf, Estimator, Kalman, Lqr, LqrLaw, Luenberger, Measurement, SampledModel,
};

impl Scenario {
    /// The controller's model and the plant's arm model (in the controller's shapes, extended
    /// to the plant's modes).
    ///
    /// # Errors
    ///
    /// [`SimError::Dynamics`] when a model cannot be built from [`Scenario::nominal`] or
    /// [`Scenario::plant_arm`] (or the controller's mode shapes cannot be extended to the plant's
    /// modes). [`Scenario::read`] and [`Scenario::from_toml`] build both once, so this happens only
    /// for a scenario whose fields were changed since.
    pub fn models(&self) -> Result<(FlexibleArm<f64>, FlexibleArm<f64>), SimError> {
        let model = FlexibleArm::<f64>::new(&self.nominal)?;
        let plant = self.plant_model(&model)?;
        Ok((model, plant))
    }

    pub(super) fn plant_model(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<FlexibleArm<f64>, SimError> {
        Ok(FlexibleArm::<f64>::with_shapes(
            &self.plant_arm,
            self.plant_shapes(model)?,
        )?)
    }

    /// The plant's assumed modes: the controller's shapes, extended to the plant's number of
    /// modes.
    pub(crate) fn plant_shapes(&self, model: &FlexibleArm<f64>) -> Result<ModeShapes, SimError> {
        Ok(if self.plant_arm.modes() == model.modes() {
            model.shapes().clone()
        } else {
            ModeShapes::for_beam(
                self.nominal.beam(),
                self.nominal.basis(),
                self.plant_arm.modes(),
            )
            .map_err(flexarm_dynamics::DynamicsError::from)?
        })
    }

    /// The plant: the arm model wrapped in hub friction, the actuator and the saturation as
    /// configured (innermost first), in any scalar type.
    ///
    /// # Errors
    ///
    /// [`SimError::Dynamics`] ([`flexarm_dynamics::DynamicsError::InvalidParameter`]) when a
    /// parameter of [`Scenario::plant_options`] is out of range: a friction coefficient negative or
    /// not finite, a friction velocity, actuator time constant or torque limit not finite and > 0
    /// (never for the options of [`Scenario::read`] or [`Scenario::from_toml`], which are checked).
    pub fn plant_on<T: Scalar>(&self, arm: FlexibleArm<T>) -> Result<Box<dyn Plant<T>>, SimError> {
        let o = self.plant_options;
        let mut plant: Box<dyn Plant<T>> = Box::new(arm);
        if let Some((b, tc, vs)) = o.friction {
            plant = Box::new(HubFriction::new(plant, b, tc, vs)?);
        }
        if let Some(ta) = o.actuator_time_constant {
            plant = Box::new(FirstOrderActuator::new(plant, ta)?);
        }
        if let Some(limit) = o.torque_limit {
            plant = Box::new(TorqueSaturation::new(plant, limit)?);
        }
        Ok(plant)
    }

    /// η of the controlled output (0 for the joint laws).
    pub fn output_eta(&self) -> f64 {
        match self.controller_kind {
            ControllerKind::PointInversion { eta }
            | ControllerKind::StableInversion { eta, .. } => eta,
            _ => 0.0,
        }
    }

    /// A fresh controller for this scenario, on the controller's model. With `[[measurement]]`
    /// and an `[estimator]` it is the law run from the estimator ([`Estimated`]): its `torque`
    /// then reads the readings y_k (one entry per measurement, as [`MeasurementSensor`] gives
    /// them), not the state.
    ///
    /// # Errors
    ///
    /// [`SimError::Dynamics`] when the controller's model cannot be built from
    /// [`Scenario::nominal`]; [`SimError::Control`] when the law cannot be designed on it (η
    /// outside (0, L], or at or beyond η* without `allow_unstable`; an open-loop deflection
    /// generator that is unstable or cannot integrate the run; for stable inversion, a trajectory
    /// without a duration, singular zero dynamics or a Picard iteration that does not converge).
    pub fn controller(&self) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        self.controller_on(&FlexibleArm::<f64>::new(&self.nominal)?)
    }

    /// For a `stable-inversion` scenario, its law on the controller's model (computed once:
    /// run it with [`Scenario::run_stable_inversion`], read its convergence with
    /// [`StableInversion::convergence`]); None for the other laws.
    pub fn stable_inversion(&self) -> Option<Result<StableInversion, SimError>> {
        match FlexibleArm::<f64>::new(&self.nominal) {
            Ok(model) => self.stable_inversion_on(&model),
            Err(e) => Some(Err(e.into())),
        }
    }

    /// Checks that the scenario's law can be built on `model`, as [`Scenario::controller_on`]
    /// would, without the precomputation of stable inversion ([`StableInversion::check`]) and
    /// without its estimator (which [`Scenario::check_buildable`] designs once, before).
    pub(crate) fn check_controller(&self, model: &FlexibleArm<f64>) -> Result<(), SimError> {
        if let ControllerKind::StableInversion {
            eta,
            preactuation,
            postactuation,
        } = self.controller_kind
        {
            let options = StableOptions {
                preactuation,
                postactuation,
                ..StableOptions::default()
            };
            return StableInversion::check(model, eta, &self.trajectory, &options)
                .map_err(SimError::from);
        }
        self.causal_controller_on(model).map(|_| ())
    }

    /// The stable-inversion law of this scenario on `model` (None for the other laws).
    fn stable_inversion_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Option<Result<StableInversion, SimError>> {
        let ControllerKind::StableInversion {
            eta,
            preactuation,
            postactuation,
        } = self.controller_kind
        else {
            return None;
        };
        let options = StableOptions {
            preactuation,
            postactuation,
            ..StableOptions::default()
        };
        Some(
            StableInversion::new(model, eta, &self.trajectory, self.gains, options)
                .map_err(SimError::from),
        )
    }

    /// A fresh controller on an already built controller's `model`.
    pub(crate) fn controller_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        self.timed_controller_on(model).map(|(c, _)| c)
    }

    /// [`Scenario::controller_on`] with the start time of the law's clock: −t_pre for stable
    /// inversion (the returned controller then reads the simulator's clock shifted by it), 0
    /// otherwise.
    pub(super) fn timed_controller_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<(Box<dyn Controller<f64> + Send>, f64), SimError> {
        if let Some(law) = self.stable_inversion_on(model) {
            let law = law?;
            let start = law.start_time();
            let law = self.estimated(model, Box::new(LaterClock { law, offset: start }))?;
            return Ok((law, start));
        }
        let law = self.causal_controller_on(model)?;
        Ok((self.estimated(model, law)?, 0.0))
    }

    /// `law` as the scenario runs it: from the estimate of its `[estimator]` (on the
    /// controller's `model`, starting at the controller's view of the initial state), or
    /// `law` itself without one.
    pub(super) fn estimated(
        &self,
        model: &FlexibleArm<f64>,
        law: Box<dyn Controller<f64> + Send>,
    ) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        Ok(match self.estimator_on(model)? {
            Some(estimator) => {
                // The initial state as the law sees it: (θ₀, δ₀, θ̇₀, δ̇₀) in its m modes.
                let mut x0 = Vec::new();
                let mut truncation = ModalTruncation::new(self.plant_arm.modes(), model.modes())?;
                Sensor::<f64>::measure(&mut truncation, 0.0, &self.initial_state, &mut x0);
                Box::new(Estimated::new(estimator, law, x0))
            }
            None => law,
        })
    }

    /// The estimator of `[estimator]` on the controller's `model`, reading the scenario's
    /// `[[measurement]]` every `simulation.sample_time` (None without one).
    ///
    /// # Errors
    /// [`SimError::Estimate`] when the estimator cannot be designed (a reading that does not
    /// fit the arm, a Riccati equation without a stabilizing solution: a state the readings
    /// do not see, e.g. θ without an encoder or a tip-angle sensor).
    pub fn estimator_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<Option<Box<dyn Estimator + Send>>, SimError> {
        let Some(e) = &self.estimation else {
            return Ok(None);
        };
        let ts = self.settings.sample_time;
        let sampled = || SampledModel::new(model, &e.measurements, ts);
        Ok(Some(match e.estimator {
            EstimatorKind::Kalman { process_noise } => {
                Box::new(Kalman::new(sampled()?, process_noise)?)
            }
            EstimatorKind::Ekf { process_noise } => {
                Box::new(Ekf::new(model, &e.measurements, ts, process_noise)?)
            }
            EstimatorKind::Luenberger { radius } => Box::new(Luenberger::new(&sampled()?, radius)?),
        }))
    }

    /// The steady-state Kalman filter of the scenario's `[[measurement]]` on the controller's
    /// model, with σ_w of its `[estimator]` ([`super::DEFAULT_PROCESS_NOISE`] for a Luenberger
    /// observer, which has none): what `flexarm design kalman` prints.
    ///
    /// # Errors
    /// [`SimError::Refused`] for a scenario without `[[measurement]]`; [`SimError::Dynamics`]
    /// when the model cannot be built; [`SimError::Estimate`] when the filter cannot be
    /// designed.
    ///
    /// ```
    /// use flexarm_sim::Scenario;
    /// let s = Scenario::from_toml(
    ///     "[[measurement]]\nkind = \"encoder\"\ncounts_per_rev = 4096\n\
    ///      [[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n\
    ///      [estimator]\nkind = \"kalman\"\n",
    ///     "estimated",
    /// )?;
    /// let kf = s.kalman_design()?;
    /// assert_eq!(kf.gain().shape(), (6, 2)); // (θ, δ₁, δ₂, θ̇, δ̇₁, δ̇₂) from two readings
    /// assert!(kf.estimator_eigenvalues()?.iter().all(|l| l.norm() < 1.0));
    /// // The run records the readings and the estimate, and summary.json its errors.
    /// let sim = s.run()?;
    /// assert_eq!((sim.record.layout.measurement_dim, sim.record.layout.estimate_dim), (2, 6));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn kalman_design(&self) -> Result<Kalman, SimError> {
        let Some(e) = &self.estimation else {
            return Err(SimError::Refused {
                reason: format!(
                    "{}: a Kalman filter needs the scenario's readings: add [[measurement]] entries and an [estimator] table",
                    self.path
                ),
            });
        };
        let process_noise = match e.estimator {
            EstimatorKind::Kalman { process_noise } | EstimatorKind::Ekf { process_noise } => {
                process_noise
            }
            EstimatorKind::Luenberger { .. } => super::DEFAULT_PROCESS_NOISE,
        };
        let model = FlexibleArm::<f64>::new(&self.nominal)?;
        let sampled = SampledModel::new(&model, &e.measurements, self.settings.sample_time)?;
        Ok(Kalman::new(sampled, process_noise)?)
    }

    /// The LQR design of the scenario on the controller's model: the sampled model (Φ, Γ; its
    /// readings those of `[[measurement]]`, or the encoder alone without them) and the
    /// regulator of the `[controller]` weights ([`LqrLaw::default_q`] and
    /// [`LqrLaw::DEFAULT_R`] for a law that is not `lqr`): what `flexarm design lqr` prints.
    ///
    /// # Errors
    /// [`SimError::Dynamics`] when the model cannot be built; [`SimError::Estimate`] when the
    /// regulator cannot be designed.
    pub fn lqr_design(&self) -> Result<(SampledModel, Lqr), SimError> {
        let model = FlexibleArm::<f64>::new(&self.nominal)?;
        self.lqr_on(&model)
    }

    fn lqr_on(&self, model: &FlexibleArm<f64>) -> Result<(SampledModel, Lqr), SimError> {
        let readings = match &self.estimation {
            Some(e) => e.measurements.clone(),
            None => vec![Measurement::encoder(None)],
        };
        let sampled = SampledModel::new(model, &readings, self.settings.sample_time)?;
        let (q, r) = match &self.lqr {
            Some(w) => (w.q.clone(), w.r),
            None => (LqrLaw::default_q(model.modes()), LqrLaw::DEFAULT_R),
        };
        let lqr = Lqr::new(&sampled, &q, r)?;
        Ok((sampled, lqr))
    }

    /// The sensor of `[[measurement]]` on the plant's arm model `plant` (every mode it has),
    /// None without one.
    ///
    /// # Errors
    /// Those of [`MeasurementSensor::with_seeds`].
    pub fn measurement_sensor(
        &self,
        plant: &FlexibleArm<f64>,
    ) -> Result<Option<MeasurementSensor>, SimError> {
        self.estimation
            .as_ref()
            .map(|e| MeasurementSensor::with_seeds(plant, &e.measurements, &e.noise_seeds))
            .transpose()
    }

    fn causal_controller_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        let m = model.modes();
        let mm = self.plant_arm.modes();
        // The generator starts from the controller's view of the initial deflection.
        let x0 = &self.initial_state;
        let delta0: Vec<f64> = x0[1..m + 1].to_vec();
        let delta_dot0: Vec<f64> = x0[mm + 2..mm + 2 + m].to_vec();
        match self.controller_kind {
            ControllerKind::JointInversionOpenLoop => Ok(Box::new(JointInversion::open_loop(
                model,
                self.gains,
                &self.trajectory,
                &delta0,
                &delta_dot0,
                self.settings.duration,
                self.options,
            )?)),
            ControllerKind::StableInversion { .. } => {
                unreachable!("stable inversion is built by timed_controller_on")
            }
            ControllerKind::Lqr => {
                let (_, lqr) = self.lqr_on(model)?;
                Ok(Box::new(LqrLaw::new(model, &lqr)))
            }
            _ => self.generic_law_on(model),
        }
    }

    /// The sensor chain of `[sensor]`: the arm state in the controller's modes, then the
    /// encoder, the noise and the delay (empty without a `[sensor]` key: the simulator's default).
    ///
    /// # Errors
    ///
    /// [`SimError::InvalidSetting`] when [`Scenario::sensor`] holds 0 encoder counts or a noise σ
    /// list that is empty or has a negative or non-finite entry; [`SimError::DimensionMismatch`]
    /// when the controller's arm has more modes than the plant's. Never for a scenario of
    /// [`Scenario::read`] or [`Scenario::from_toml`] left unchanged: they build its sensor once.
    pub fn sensor_chain(&self) -> Result<SensorChain<f64>, SimError> {
        let mut chain = SensorChain::new();
        let (m, mm) = (self.nominal.modes(), self.plant_arm.modes());
        let s = &self.sensor;
        if s.encoder_counts_per_rev.is_none() && s.noise.is_none() && s.delay_samples == 0 {
            // The simulator's default (the controller's modes of the arm state).
            return Ok(chain);
        }
        chain = chain.then(ModalTruncation::new(mm, m)?);
        if let Some(c) = self.sensor.encoder_counts_per_rev {
            chain = chain.then(EncoderQuantization::new(c)?);
        }
        if let Some((std, seed)) = &self.sensor.noise {
            chain = chain.then(GaussianNoise::new(std.clone(), *seed)?);
        }
        if self.sensor.delay_samples > 0 {
            chain = chain.then(Delay::new(self.sensor.delay_samples));
        }
        Ok(chain)
    }

    /// The law of the scenario on `model`, for the laws that exist in every scalar type.
    pub(crate) fn generic_law_on<T: Scalar + Send>(
        &self,
        model: &FlexibleArm<T>,
    ) -> Result<Box<dyn Controller<T> + Send>, SimError> {
        Ok(match self.controller_kind {
            ControllerKind::None => Box::new(()),
            ControllerKind::Pd => Box::new(Pd::new(model, self.gains)),
            ControllerKind::PdFeedforward => Box::new(PdFeedforward::new(model, self.gains)),
            ControllerKind::JointInversion => Box::new(JointInversion::closed_loop(
                model,
                self.gains,
                self.options,
            )?),
            ControllerKind::PointInversion { eta } => {
                Box::new(PointInversion::new(model, eta, self.gains, self.options)?)
            }
            other => {
                return Err(SimError::Refused {
                    reason: format!(
                        "{}: `controller.kind` = \"{}\" has no dual-number form (it is built \
                         in f64 only); sensitivities support none, pd, pd-feedforward, \
                         joint-inversion and point-inversion",
                        self.path,
                        other.as_str()
                    ),
                });
            }
        })
    }
}
