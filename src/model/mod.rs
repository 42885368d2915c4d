//! The 23-DOF linear model of the MR-73 car (thesis ch. 2, sec. 4.2): DOFs, elements, matrices.
//!
//! `dof` names the coordinates and wheels, `elements` builds every spring-damper as a
//! stiffness, a damping and a deformation vector, and `assembly` sums them into M, C, K, K_F,
//! C_F for one passenger load. The modal stage above decomposes these matrices.

pub mod assembly;
pub mod dof;
pub mod elements;

pub use assembly::{
    bogie_point, car_floor_point, check_load, dof_output, Model, ModelError, SystemMatrices,
};
pub use dof::{AxleId, Body, BogieId, Dof, Motion, Side, Wheel, N_DOF, N_WHEEL};
pub use elements::{DofVector, Element, ElementKind};

#[cfg(test)]
mod tests;
