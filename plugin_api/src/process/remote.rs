//! The sampler and the objective that run in a plugin host process, as the registry hands them
//! out: each call is one round trip over its [`Connection`], and its output is checked again on
//! this side.

use std::sync::Arc;

use super::protocol::{Frame, EVALUATE, SAMPLE};
use super::Connection;
use crate::host::{check_coordinates, check_values};
use crate::{Objective, PluginError, Sampler, Sense, StabilitySample, StrategyKind};

/// A sampler running in a plugin host process. Its output is checked again on this side.
pub(crate) struct RemoteSampler {
    conn: Arc<Connection>,
    name: String,
    id: u64,
}

impl RemoteSampler {
    pub(crate) fn create(
        conn: Arc<Connection>,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let (id, _) = conn.create(StrategyKind::Sampler, name, params)?;
        Ok(Self {
            conn,
            name: name.to_string(),
            id,
        })
    }
}

impl Drop for RemoteSampler {
    fn drop(&mut self) {
        self.conn.destroy(self.id);
    }
}

impl Sampler for RemoteSampler {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        crate::host::check_sample_buffer(&self.name, n, dims, out.len())?;
        let mut req = Frame::new(SAMPLE);
        req.u64(self.id).u64(n as u64).u64(dims as u64).u64(seed);
        self.conn.numbers(&self.name, &mut req, "sampling", out)?;
        check_coordinates(&self.name, out, dims)
    }
}

/// An objective running in a plugin host process. Its values are checked again on this side.
pub(crate) struct RemoteObjective {
    conn: Arc<Connection>,
    name: String,
    id: u64,
    values: Vec<(String, Sense)>,
}

impl RemoteObjective {
    pub(crate) fn create(
        conn: Arc<Connection>,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let (id, values) = conn.create(StrategyKind::Objective, name, params)?;
        Ok(Self {
            conn,
            name: name.to_string(),
            id,
            values,
        })
    }
}

impl Drop for RemoteObjective {
    fn drop(&mut self) {
        self.conn.destroy(self.id);
    }
}

impl Objective for RemoteObjective {
    fn values(&self) -> Vec<(String, Sense)> {
        self.values.clone()
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        crate::host::check_value_buffer(&self.name, self.values.len(), out.len())?;
        let mut req = Frame::new(EVALUATE);
        req.u64(self.id).sample(nominal).u64(samples.len() as u64);
        for s in samples {
            req.sample(s);
        }
        self.conn.numbers(&self.name, &mut req, "evaluating", out)?;
        check_values(&self.name, out, &self.values)
    }
}
