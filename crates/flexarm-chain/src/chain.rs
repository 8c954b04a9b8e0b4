//! The validated description of a planar chain: links, hubs, payload, gravity.

use crate::ChainError;
use flexarm_modes::{Beam, BeamParameters, ModalQuantities, ModeBasis, ModeShapes};

/// The most links a [`Chain`] accepts.
pub const MAX_LINKS: usize = 16;

/// The most assumed modes per link (the model is dense in its n + Σm_i coordinates).
pub const MAX_LINK_MODES: usize = 50;

/// One link of a planar chain and the joint that drives it: a uniform Euler–Bernoulli beam of
/// length l, mass per length ρA and flexural rigidity EI with m assumed modes and modal
/// damping f_j = c·√k_j (as the one-link model), driven at its base by a hub whose rotor
/// inertia Jh turns with the link's base frame, and whose stator mass mh sits at the tip of
/// the previous link (for the first link the hub is on the fixed base and has no mass).
///
/// Built with [`Link::new`] and the `with_*` methods; validated by [`ChainBuilder::build`],
/// whose errors name the key (`link[i].length`, …). Units are the caller's, consistent.
///
/// ```
/// use flexarm_chain::Link;
/// let link = Link::new(0.5, 0.2, 1.0).with_modes(2).with_hub_inertia(0.1);
/// assert_eq!(link.modes(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    length: f64,
    mass_per_length: f64,
    flexural_rigidity: f64,
    modes: usize,
    basis: ModeBasis,
    modal_damping: f64,
    hub_inertia: f64,
    hub_mass: f64,
}

impl Link {
    /// A link of length l, mass per length ρA and flexural rigidity EI, with two clamped-mass
    /// modes, no damping, no hub inertia and no hub mass.
    pub fn new(length: f64, mass_per_length: f64, flexural_rigidity: f64) -> Self {
        Self {
            length,
            mass_per_length,
            flexural_rigidity,
            modes: 2,
            basis: ModeBasis::ClampedMass,
            modal_damping: 0.0,
            hub_inertia: 0.0,
            hub_mass: 0.0,
        }
    }
    /// The number m of assumed modes (0: a rigid link).
    pub fn with_modes(self, modes: usize) -> Self {
        Self { modes, ..self }
    }
    /// The modal basis: clamped-mass modes of the link carrying everything beyond it (the
    /// default, De Luca & Siciliano 1991), or clamped-free modes.
    pub fn with_basis(self, basis: ModeBasis) -> Self {
        Self { basis, ..self }
    }
    /// c in f_j = c·√k_j.
    pub fn with_modal_damping(self, modal_damping: f64) -> Self {
        Self {
            modal_damping,
            ..self
        }
    }
    /// The rotor inertia Jh of the joint driving this link (mass·length²).
    pub fn with_hub_inertia(self, hub_inertia: f64) -> Self {
        Self {
            hub_inertia,
            ..self
        }
    }
    /// The mass mh of the joint driving this link, carried at the previous link's tip (must be
    /// 0 for the first link).
    pub fn with_hub_mass(self, hub_mass: f64) -> Self {
        Self { hub_mass, ..self }
    }
    /// l (length).
    pub fn length(&self) -> f64 {
        self.length
    }
    /// ρA (mass/length).
    pub fn mass_per_length(&self) -> f64 {
        self.mass_per_length
    }
    /// EI (force·length²).
    pub fn flexural_rigidity(&self) -> f64 {
        self.flexural_rigidity
    }
    /// m.
    pub fn modes(&self) -> usize {
        self.modes
    }
    /// The modal basis.
    pub fn basis(&self) -> ModeBasis {
        self.basis
    }
    /// c.
    pub fn modal_damping(&self) -> f64 {
        self.modal_damping
    }
    /// Jh.
    pub fn hub_inertia(&self) -> f64 {
        self.hub_inertia
    }
    /// mh.
    pub fn hub_mass(&self) -> f64 {
        self.hub_mass
    }
    /// ρA·l.
    pub fn mass(&self) -> f64 {
        self.mass_per_length * self.length
    }
}

/// The body at the last link's tip: mass and inertia about the tip (mass·length²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Payload {
    /// Mass.
    pub mass: f64,
    /// Moment of inertia about the tip.
    pub inertia: f64,
}

/// A validated planar chain of n flexible links (De Luca & Siciliano 1991): the links in order
/// from the base, the payload at the last tip and the gravity acceleration along −y (0: a
/// horizontal plane, the default, as the paper's arm).
///
/// Built by [`Chain::builder`]. Each link's modes are the clamped-mass modes of that link
/// carrying at its tip a point mass equal to all the mass beyond it and an inertia equal to the
/// inertia of everything beyond about its tip in the extended (straight) configuration
/// ([`Chain::tip_load`]); the static-moment coupling is neglected in these boundary conditions,
/// not in the model.
///
/// ```
/// use flexarm_chain::{Chain, Link, Payload};
/// let chain = Chain::builder()
///     .link(Link::new(0.5, 0.2, 1.0).with_hub_inertia(0.1))
///     .link(Link::new(0.5, 0.2, 1.0).with_hub_inertia(0.1).with_hub_mass(1.0))
///     .payload(Payload { mass: 0.1, inertia: 0.0005 })
///     .build()?;
/// // Link 1 carries hub 2, link 2 and the payload: 1 + 0.1 + 0.1 kg.
/// assert!((chain.tip_load(0).0 - 1.2).abs() < 1e-12);
/// # Ok::<(), flexarm_chain::ChainError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    links: Vec<Link>,
    payload: Payload,
    gravity: f64,
}

/// Builder of a [`Chain`]: links in order from the base, then [`ChainBuilder::build`].
#[derive(Debug, Clone, Default)]
pub struct ChainBuilder {
    links: Vec<Link>,
    payload: Payload,
    gravity: f64,
}

impl ChainBuilder {
    /// Appends a link.
    pub fn link(mut self, link: Link) -> Self {
        self.links.push(link);
        self
    }
    /// The payload at the last tip (default none).
    pub fn payload(mut self, payload: Payload) -> Self {
        self.payload = payload;
        self
    }
    /// Gravity acceleration g along −y (default 0: a horizontal plane).
    pub fn gravity(mut self, gravity: f64) -> Self {
        self.gravity = gravity;
        self
    }
    /// Validates and builds the chain.
    ///
    /// # Errors
    /// [`ChainError::NoLinks`], [`ChainError::TooManyLinks`] beyond [`MAX_LINKS`], and
    /// [`ChainError::InvalidParameter`] naming the key: l, ρA, EI finite and > 0; m at most
    /// [`MAX_LINK_MODES`]; c, Jh, mh, the payload's mass and inertia finite and ≥ 0; the first
    /// link's hub mass 0 (it sits on the fixed base); g finite.
    pub fn build(self) -> Result<Chain, ChainError> {
        if self.links.is_empty() {
            return Err(ChainError::NoLinks);
        }
        if self.links.len() > MAX_LINKS {
            return Err(ChainError::TooManyLinks {
                requested: self.links.len(),
                limit: MAX_LINKS,
            });
        }
        let bad =
            |key: String, value: f64, reason| ChainError::InvalidParameter { key, value, reason };
        for (i, l) in self.links.iter().enumerate() {
            let key = |k: &str| format!("link[{i}].{k}");
            for (k, v) in [
                ("length", l.length),
                ("mass_per_length", l.mass_per_length),
                ("flexural_rigidity", l.flexural_rigidity),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(key(k), v, "must be finite and > 0"));
                }
            }
            for (k, v) in [
                ("modal_damping", l.modal_damping),
                ("hub_inertia", l.hub_inertia),
                ("hub_mass", l.hub_mass),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(bad(key(k), v, "must be finite and >= 0"));
                }
            }
            if l.modes > MAX_LINK_MODES {
                return Err(bad(key("modes"), l.modes as f64, "must be at most 50"));
            }
            if i == 0 && l.hub_mass != 0.0 {
                return Err(bad(
                    key("hub_mass"),
                    l.hub_mass,
                    "must be 0: the first hub sits on the fixed base",
                ));
            }
        }
        for (k, v) in [
            ("payload.mass", self.payload.mass),
            ("payload.inertia", self.payload.inertia),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(k.into(), v, "must be finite and >= 0"));
            }
        }
        if !self.gravity.is_finite() {
            return Err(bad("gravity".into(), self.gravity, "must be finite"));
        }
        Ok(Chain {
            links: self.links,
            payload: self.payload,
            gravity: self.gravity,
        })
    }
}

impl Chain {
    /// An empty builder.
    pub fn builder() -> ChainBuilder {
        ChainBuilder::default()
    }

    /// The two-link benchmark arm of the chain's tests and `scenarios/two_link.toml` (after De
    /// Luca & Siciliano 1991, SI units): l₁ = l₂ = 0.5 m, ρA = 0.2 kg/m, EI = 1 N·m², two
    /// clamped-mass modes per link, no damping, Jh₁ = Jh₂ = 0.1 kg·m², mh₂ = 1 kg, payload
    /// 0.1 kg and 0.0005 kg·m², horizontal plane.
    ///
    /// # Errors
    /// Those of [`ChainBuilder::build`] (none for these values).
    pub fn two_link_benchmark() -> Result<Self, ChainError> {
        let link = Link::new(0.5, 0.2, 1.0).with_hub_inertia(0.1);
        Self::builder()
            .link(link)
            .link(link.with_hub_mass(1.0))
            .payload(Payload {
                mass: 0.1,
                inertia: 0.0005,
            })
            .build()
    }

    /// The one-link chain of a one-link arm: its beam as the link, its payload at the tip, its
    /// hub inertia, modes, basis and damping (a model of it is the arm's model, term by term).
    ///
    /// # Errors
    /// Those of [`ChainBuilder::build`] (none for a validated arm).
    ///
    /// ```
    /// use flexarm_chain::Chain;
    /// use flexarm_dynamics::Arm;
    /// let chain = Chain::one_link(&Arm::de_luca_siciliano_1989()?)?;
    /// assert_eq!((chain.len(), chain.dof()), (1, 3));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn one_link(arm: &flexarm_dynamics::Arm) -> Result<Self, ChainError> {
        let b = arm.beam();
        Self::builder()
            .link(
                Link::new(b.length(), b.mass_per_length(), b.flexural_rigidity())
                    .with_modes(arm.modes())
                    .with_basis(arm.basis())
                    .with_modal_damping(arm.modal_damping())
                    .with_hub_inertia(arm.hub_inertia()),
            )
            .payload(Payload {
                mass: b.payload_mass(),
                inertia: b.payload_inertia(),
            })
            .build()
    }

    /// The links, from the base.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// The payload.
    pub fn payload(&self) -> Payload {
        self.payload
    }
    /// g along −y.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// A copy with another gravity (validated as by [`ChainBuilder::build`]).
    ///
    /// # Errors
    /// [`ChainError::InvalidParameter`] for a non-finite g.
    pub fn with_gravity(&self, gravity: f64) -> Result<Self, ChainError> {
        ChainBuilder {
            links: self.links.clone(),
            payload: self.payload,
            gravity,
        }
        .build()
    }
    /// A copy with link `i` replaced (validated as by [`ChainBuilder::build`]).
    ///
    /// # Errors
    /// Those of [`ChainBuilder::build`]; [`ChainError::DimensionMismatch`] for `i` out of range.
    pub fn with_link(&self, i: usize, link: Link) -> Result<Self, ChainError> {
        if i >= self.links.len() {
            return Err(ChainError::DimensionMismatch {
                what: "link index",
                expected: self.links.len(),
                got: i,
            });
        }
        let mut links = self.links.clone();
        links[i] = link;
        ChainBuilder {
            links,
            payload: self.payload,
            gravity: self.gravity,
        }
        .build()
    }
    /// The same chain with rigid links (no modes): the rigid-body model that the rigid-design
    /// laws compute torques on.
    pub fn rigid(&self) -> Self {
        Self {
            links: self.links.iter().map(|l| l.with_modes(0)).collect(),
            payload: self.payload,
            gravity: self.gravity,
        }
    }
    /// A copy with every link's number of modes set to `modes` (validated as by
    /// [`ChainBuilder::build`]).
    ///
    /// # Errors
    /// [`ChainError::InvalidParameter`] (`link[0].modes`) beyond [`MAX_LINK_MODES`].
    pub fn with_modes(&self, modes: usize) -> Result<Self, ChainError> {
        ChainBuilder {
            links: self.links.iter().map(|l| l.with_modes(modes)).collect(),
            payload: self.payload,
            gravity: self.gravity,
        }
        .build()
    }
    /// Number of links n.
    pub fn len(&self) -> usize {
        self.links.len()
    }
    /// Always false (a chain has a link).
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }
    /// Number of generalized coordinates N = n + Σ m_i: q = (θ₁ … θ_n, δ₁, …, δ_n), each δ_i
    /// holding link i's m_i modal amplitudes.
    pub fn dof(&self) -> usize {
        self.links.len() + self.links.iter().map(Link::modes).sum::<usize>()
    }
    /// The work of one evaluation of the chain's right-hand side in the unit of the
    /// simulator's work budget (plant evaluations × state size), 2N + N³/200 for N = [`Chain::dof`]
    /// coordinates: the state, and the dense N × N LDLᵀ factorization of B(q) (N³/3
    /// multiply-adds), which dominates from a few dozen coordinates on. Calibrated on measured
    /// evaluations: the two-link benchmark (N = 6, about 0.12 µs, 13 units) and sixteen links
    /// of fifty modes (N = 816, about 30 ms, 2.7·10⁶ units) cost about 10 ns per unit, as the
    /// one-link arm's evaluation does per state entry. `FlexibleChain`'s
    /// `MultiPlant::evaluation_work`.
    ///
    /// ```
    /// let chain = flexarm_chain::Chain::two_link_benchmark()?;
    /// assert_eq!(chain.evaluation_work(), 12.0 + 216.0 / 200.0);
    /// # Ok::<(), flexarm_chain::ChainError>(())
    /// ```
    pub fn evaluation_work(&self) -> f64 {
        let n = self.dof() as f64;
        2.0 * n + n * n * n / 200.0
    }
    /// Index in q of link i's first modal amplitude.
    pub fn delta_offset(&self, i: usize) -> usize {
        self.links.len() + self.links[..i].iter().map(Link::modes).sum::<usize>()
    }

    /// The load (M_i, J_i) link i's clamped-mass modes carry at its tip: M_i the mass of
    /// everything beyond the tip (the hub masses, links and payload), J_i their inertia about
    /// the tip with the chain straight, Σ_{k>i} [Jh_k + mh_k a_k² + ρA_k((a_k + l_k)³ − a_k³)/3] +
    /// m_p a²_{n+1} + J_p, a_k the distance from link i's tip to joint k (De Luca & Siciliano
    /// 1991, boundary conditions of link i).
    ///
    /// # Panics
    /// If `i` is not below [`Chain::len`].
    #[track_caller]
    pub fn tip_load(&self, i: usize) -> (f64, f64) {
        assert!(i < self.links.len(), "link {i} of {}", self.links.len());
        let (mut mass, mut inertia, mut a) = (0.0, 0.0, 0.0);
        for l in &self.links[i + 1..] {
            let rho = l.mass_per_length;
            mass += l.hub_mass + l.mass();
            inertia += l.hub_inertia
                + l.hub_mass * a * a
                + rho * ((a + l.length).powi(3) - a.powi(3)) / 3.0;
            a += l.length;
        }
        mass += self.payload.mass;
        inertia += self.payload.mass * a * a + self.payload.inertia;
        (mass, inertia)
    }

    /// Link i's beam with its tip load ([`Chain::tip_load`]) as the payload: the clamped-mass
    /// problem whose modes link i uses.
    ///
    /// # Errors
    /// [`ChainError::Modes`] if the beam is refused (derived quantities out of range).
    ///
    /// # Panics
    /// If `i` is not below [`Chain::len`].
    #[track_caller]
    pub fn link_beam(&self, i: usize) -> Result<Beam, ChainError> {
        let (tip_mass, tip_inertia) = self.tip_load(i);
        let l = &self.links[i];
        Beam::new(BeamParameters {
            length: l.length,
            mass_per_length: l.mass_per_length,
            flexural_rigidity: l.flexural_rigidity,
            payload_mass: tip_mass,
            payload_inertia: tip_inertia,
        })
        .map_err(|source| ChainError::Modes {
            link: i,
            tip_mass,
            tip_inertia,
            source,
        })
    }

    /// Link i's mode shapes ([`Chain::link_beam`] in the link's basis).
    ///
    /// # Errors
    /// [`ChainError::Modes`].
    ///
    /// # Panics
    /// If `i` is not below [`Chain::len`].
    #[track_caller]
    pub fn link_shapes(&self, i: usize) -> Result<ModeShapes, ChainError> {
        let beam = self.link_beam(i)?;
        let l = &self.links[i];
        ModeShapes::for_beam(&beam, l.basis, l.modes).map_err(|source| self.modes_error(i, source))
    }

    /// Link i's modal quantities (β_j, natural frequencies of its clamped-mass problem, k_j, …).
    ///
    /// # Errors
    /// [`ChainError::Modes`].
    ///
    /// # Panics
    /// If `i` is not below [`Chain::len`].
    #[track_caller]
    pub fn link_modes(&self, i: usize) -> Result<ModalQuantities, ChainError> {
        Ok(self.link_problem(i)?.1)
    }

    /// Link i's mode shapes and modal quantities, from one solution of its eigenproblem.
    ///
    /// # Errors
    /// [`ChainError::Modes`].
    ///
    /// # Panics
    /// If `i` is not below [`Chain::len`].
    #[track_caller]
    pub fn link_problem(&self, i: usize) -> Result<(ModeShapes, ModalQuantities), ChainError> {
        let beam = self.link_beam(i)?;
        let l = &self.links[i];
        let shapes = ModeShapes::for_beam(&beam, l.basis, l.modes)
            .map_err(|source| self.modes_error(i, source))?;
        let q = ModalQuantities::try_new(&beam, &shapes)
            .map_err(|source| self.modes_error(i, source))?;
        Ok((shapes, q))
    }

    fn modes_error(&self, i: usize, source: flexarm_modes::ModesError) -> ChainError {
        let (tip_mass, tip_inertia) = self.tip_load(i);
        ChainError::Modes {
            link: i,
            tip_mass,
            tip_inertia,
            source,
        }
    }
}
