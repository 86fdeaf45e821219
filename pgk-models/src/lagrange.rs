//! Lagrangian mechanics on the symbolic engine: from kinetic and potential energy to the
//! mass matrix, the Christoffel-form Coriolis matrix, the Coriolis vector and gravity
//! (the forms of docs/model.md section 4: `M·q̈ + C·q̇ + G = Q`).

use pgk_symbolic::{Graph, Id, Result, Symbol, TimeDerivative};

/// Generalised coordinates `q`, their rates `q̇` and accelerations `q̈`, as symbols.
#[derive(Clone, Debug)]
pub struct Coordinates {
    /// Coordinates.
    pub q: Vec<Symbol>,
    /// Rates.
    pub qd: Vec<Symbol>,
    /// Accelerations.
    pub qdd: Vec<Symbol>,
}

impl Coordinates {
    /// Creates symbols `name`, `name_d`, `name_dd` for each name.
    pub fn new(g: &mut Graph, names: &[&str]) -> Coordinates {
        Coordinates {
            q: names.iter().map(|n| g.symbol(n)).collect(),
            qd: names.iter().map(|n| g.symbol(&format!("{n}_d"))).collect(),
            qdd: names.iter().map(|n| g.symbol(&format!("{n}_dd"))).collect(),
        }
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// Whether there are no coordinates.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// The total time derivative for these coordinates.
    pub fn time_derivative(&self, g: &Graph) -> TimeDerivative {
        TimeDerivative::new(g, &self.q, &self.qd, &self.qdd)
    }

    /// The expressions of the rates.
    pub fn rates(&self, g: &Graph) -> Vec<Id> {
        self.qd.iter().map(|&s| g.sym(s)).collect()
    }

    /// The expressions of the accelerations.
    pub fn accels(&self, g: &Graph) -> Vec<Id> {
        self.qdd.iter().map(|&s| g.sym(s)).collect()
    }
}

/// The terms of `M(q)·q̈ + C(q, q̇)·q̇ + G(q) = Q`.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// `M_jk = ∂²T/∂q̇_j∂q̇_k`, symmetric.
    pub mass: Vec<Vec<Id>>,
    /// `C_jk = Σ_l Γ_jkl q̇_l` with Christoffel symbols of the first kind, so `Ṁ − 2C` is
    /// skew-symmetric.
    pub coriolis: Vec<Vec<Id>>,
    /// `C·q̇`, computed as `Ṁ·q̇ − ∂T/∂q` without forming the Christoffel tensor.
    pub coriolis_vector: Vec<Id>,
    /// `G_j = ∂V/∂q_j`.
    pub gravity: Vec<Id>,
    /// `Q = M·q̈ + C·q̇ + G`.
    pub forces: Vec<Id>,
}

/// `Σ a_i·b_i`.
pub fn dot(g: &mut Graph, a: &[Id], b: &[Id]) -> Id {
    let p: Vec<Id> = a.iter().zip(b).map(|(&x, &y)| g.mul(x, y)).collect();
    g.sum(&p)
}

/// `A·v`.
pub fn mat_vec(g: &mut Graph, a: &[Vec<Id>], v: &[Id]) -> Vec<Id> {
    a.iter().map(|row| dot(g, row, v)).collect()
}

/// The Christoffel-form Coriolis matrix of a mass matrix `M(q)` (docs/model.md section 4):
/// `C_jk = Σ_l ½ (∂M_jk/∂q_l + ∂M_jl/∂q_k − ∂M_kl/∂q_j) q̇_l`.
pub fn christoffel_coriolis(
    g: &mut Graph,
    c: &Coordinates,
    mass: &[Vec<Id>],
) -> Result<Vec<Vec<Id>>> {
    let rates = c.rates(g);
    christoffel(g, mass, &rates, |g, l, e| g.diff(e, c.q[l]))
}

/// The Christoffel-form Coriolis matrix of `mass` for rates `rates`, with the partial
/// derivative `∂e/∂q_l` given by `partial(g, l, e)`, so that coordinates whose derivatives
/// involve bound symbols (the 6-PGK's leg lengths) use their own derivations.
pub fn christoffel(
    g: &mut Graph,
    mass: &[Vec<Id>],
    rates: &[Id],
    mut partial: impl FnMut(&mut Graph, usize, Id) -> Result<Id>,
) -> Result<Vec<Vec<Id>>> {
    let n = rates.len();
    let zero = g.int(0);
    // dm[l][j][k] = ∂M_jk/∂q_l
    let mut dm = vec![vec![vec![zero; n]; n]; n];
    for (l, dml) in dm.iter_mut().enumerate() {
        for j in 0..n {
            for k in j..n {
                let d = partial(g, l, mass[j][k])?;
                dml[j][k] = d;
                dml[k][j] = d;
            }
        }
    }
    let mut cm = vec![vec![zero; n]; n];
    for j in 0..n {
        for k in 0..n {
            let mut terms = Vec::with_capacity(n);
            for l in 0..n {
                let s = g.linear(
                    0.0,
                    &[(dm[l][j][k], 0.5), (dm[k][j][l], 0.5), (dm[j][k][l], -0.5)],
                );
                terms.push(g.mul(s, rates[l]));
            }
            cm[j][k] = g.sum(&terms);
        }
    }
    Ok(cm)
}

/// Derives the dynamics from the kinetic energy `t` (a quadratic form in `q̇`) and the
/// potential energy `v` (a function of `q` only).
pub fn derive(g: &mut Graph, c: &Coordinates, t: Id, v: Id) -> Result<Dynamics> {
    let mass = g.hessian(t, &c.qd)?;
    let gravity = g.gradient(v, &c.q)?;
    let qd = c.rates(g);
    let mut td = c.time_derivative(g);
    // (C·q̇)_j = Σ_k (dM_jk/dt)·q̇_k − ∂T/∂q_j (M depends on q only, so dM/dt has no q̈).
    let mut coriolis_vector = Vec::with_capacity(c.len());
    for (j, row) in mass.iter().enumerate() {
        let mdot: Vec<Id> = row.iter().map(|&m| td.apply(g, m)).collect::<Result<_>>()?;
        let a = dot(g, &mdot, &qd);
        let b = g.diff(t, c.q[j])?;
        coriolis_vector.push(g.sub(a, b));
    }
    let coriolis = christoffel_coriolis(g, c, &mass)?;
    let qdd = c.accels(g);
    let mq = mat_vec(g, &mass, &qdd);
    let forces = (0..c.len())
        .map(|j| g.sum(&[mq[j], coriolis_vector[j], gravity[j]]))
        .collect();
    Ok(Dynamics {
        mass,
        coriolis,
        coriolis_vector,
        gravity,
        forces,
    })
}

/// Flattens a matrix row by row.
pub fn flatten(m: &[Vec<Id>]) -> Vec<Id> {
    m.iter().flatten().copied().collect()
}
