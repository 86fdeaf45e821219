//! Small vector and matrix functions over expressions, enough to write a mechanical model
//! naturally: 3-vectors, 3×3 matrices (rotations), dot and cross products, matrix
//! products, gradients, Jacobians and Hessians.

use crate::{Graph, Id, Result, Symbol};

/// A 3-vector of expressions.
pub type Vec3 = [Id; 3];
/// A 3×3 matrix of expressions, row-major: `m[row][col]`.
pub type Mat3 = [[Id; 3]; 3];

impl Graph {
    /// A 3-vector of constants.
    pub fn vec3_const(&mut self, v: [f64; 3]) -> Result<Vec3> {
        Ok([
            self.constant(v[0])?,
            self.constant(v[1])?,
            self.constant(v[2])?,
        ])
    }

    /// `a + b`.
    pub fn vadd(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        [
            self.add(a[0], b[0]),
            self.add(a[1], b[1]),
            self.add(a[2], b[2]),
        ]
    }

    /// `a − b`.
    pub fn vsub(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        [
            self.sub(a[0], b[0]),
            self.sub(a[1], b[1]),
            self.sub(a[2], b[2]),
        ]
    }

    /// `k·a` for an expression `k`.
    pub fn vscale(&mut self, k: Id, a: Vec3) -> Vec3 {
        [self.mul(k, a[0]), self.mul(k, a[1]), self.mul(k, a[2])]
    }

    /// `a·b`.
    pub fn dot(&mut self, a: Vec3, b: Vec3) -> Id {
        let p = [
            self.mul(a[0], b[0]),
            self.mul(a[1], b[1]),
            self.mul(a[2], b[2]),
        ];
        self.sum(&p)
    }

    /// `|a|²`.
    pub fn norm2(&mut self, a: Vec3) -> Id {
        self.dot(a, a)
    }

    /// `a × b`.
    pub fn cross(&mut self, a: Vec3, b: Vec3) -> Vec3 {
        let mut c = [a[0]; 3];
        for (i, ci) in c.iter_mut().enumerate() {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let p = self.mul(a[j], b[k]);
            let q = self.mul(a[k], b[j]);
            *ci = self.sub(p, q);
        }
        c
    }

    /// `A·v`.
    pub fn mat_vec(&mut self, m: &Mat3, v: Vec3) -> Vec3 {
        [self.dot(m[0], v), self.dot(m[1], v), self.dot(m[2], v)]
    }

    /// `Aᵀ`.
    pub fn transpose(&self, m: &Mat3) -> Mat3 {
        let mut t = *m;
        for (i, row) in m.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                t[j][i] = x;
            }
        }
        t
    }

    /// `A·B`.
    pub fn mat_mul(&mut self, a: &Mat3, b: &Mat3) -> Mat3 {
        let bt = self.transpose(b);
        let mut c = *a;
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = self.dot(a[i], bt[j]);
            }
        }
        c
    }

    /// Rotation about the x axis by `angle` (rad).
    pub fn rot_x(&mut self, angle: Id) -> Mat3 {
        let (s, c) = (self.sin(angle), self.cos(angle));
        let (z, o, ns) = (self.int(0), self.int(1), self.neg(s));
        [[o, z, z], [z, c, ns], [z, s, c]]
    }

    /// Rotation about the y axis by `angle` (rad).
    pub fn rot_y(&mut self, angle: Id) -> Mat3 {
        let (s, c) = (self.sin(angle), self.cos(angle));
        let (z, o, ns) = (self.int(0), self.int(1), self.neg(s));
        [[c, z, s], [z, o, z], [ns, z, c]]
    }

    /// Rotation about the z axis by `angle` (rad).
    pub fn rot_z(&mut self, angle: Id) -> Mat3 {
        let (s, c) = (self.sin(angle), self.cos(angle));
        let (z, o, ns) = (self.int(0), self.int(1), self.neg(s));
        [[c, ns, z], [s, c, z], [z, z, o]]
    }

    /// The vector `w` of a skew-symmetric matrix `[w]×` (read off its lower-left entries:
    /// `w = (m₂₁, m₀₂, m₁₀)`).
    pub fn unskew(&self, m: &Mat3) -> Vec3 {
        [m[2][1], m[0][2], m[1][0]]
    }

    /// `∂e/∂s` for each symbol of `vars`.
    pub fn gradient(&mut self, e: Id, vars: &[Symbol]) -> Result<Vec<Id>> {
        vars.iter().map(|&v| self.diff(e, v)).collect()
    }

    /// The Jacobian `J[i][j] = ∂fᵢ/∂vⱼ`.
    pub fn jacobian(&mut self, f: &[Id], vars: &[Symbol]) -> Result<Vec<Vec<Id>>> {
        f.iter().map(|&e| self.gradient(e, vars)).collect()
    }

    /// The Hessian `H[i][j] = ∂²e/∂vᵢ∂vⱼ` (the upper triangle is computed, the lower
    /// mirrored, so the result is exactly symmetric).
    pub fn hessian(&mut self, e: Id, vars: &[Symbol]) -> Result<Vec<Vec<Id>>> {
        let grad = self.gradient(e, vars)?;
        let n = vars.len();
        let mut h = vec![vec![e; n]; n];
        for i in 0..n {
            for j in i..n {
                let d = self.diff(grad[i], vars[j])?;
                h[i][j] = d;
                h[j][i] = d;
            }
        }
        Ok(h)
    }
}
