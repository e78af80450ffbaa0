//! Query pools: timestamps and pipeline statistics.

use super::device::Device;
use super::{call, VkResult};
use ash::vk;
use std::sync::Arc;

/// A query pool (timestamps or pipeline statistics).
pub struct QueryPool {
    device: Arc<Device>,
    pub(super) raw: vk::QueryPool,
    pub(super) count: u32,
    values_per_query: usize,
}

impl QueryPool {
    /// Creates `count` timestamp queries.
    pub fn timestamps(device: &Arc<Device>, name: &str, count: u32) -> VkResult<Self> {
        Self::new(
            device,
            name,
            vk::QueryType::TIMESTAMP,
            count,
            vk::QueryPipelineStatisticFlags::empty(),
            1,
        )
    }

    /// Creates `count` pipeline-statistics queries for `flags`.
    pub fn statistics(
        device: &Arc<Device>,
        name: &str,
        count: u32,
        flags: vk::QueryPipelineStatisticFlags,
    ) -> VkResult<Self> {
        let values = flags.as_raw().count_ones() as usize;
        Self::new(
            device,
            name,
            vk::QueryType::PIPELINE_STATISTICS,
            count,
            flags,
            values,
        )
    }

    fn new(
        device: &Arc<Device>,
        name: &str,
        kind: vk::QueryType,
        count: u32,
        flags: vk::QueryPipelineStatisticFlags,
        values_per_query: usize,
    ) -> VkResult<Self> {
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(kind)
            .query_count(count)
            .pipeline_statistics(flags);
        let raw = call("vkCreateQueryPool", name, || {
            // SAFETY: a valid create info; statistics are only asked for where the feature is
            // on.
            unsafe { device.raw.create_query_pool(&info, None) }
        })?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
            count,
            values_per_query,
        })
    }

    /// Reads all queries' results (64-bit, waiting for availability), `values_per_query`
    /// values per query, in order.
    pub fn results(&self) -> VkResult<Vec<u64>> {
        let flags = vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT;
        let n = self.count as usize;
        // ash takes the query count from the slice length and the stride from the element
        // type, so each query's values are one element.
        macro_rules! read {
            ($k:literal) => {{
                let mut data = vec![[0u64; $k]; n];
                call("vkGetQueryPoolResults", "", || {
                    // SAFETY: every query was reset and written by a completed submission; the
                    // slice holds exactly `count` queries of `$k` 64-bit values each.
                    unsafe {
                        self.device
                            .raw
                            .get_query_pool_results(self.raw, 0, &mut data, flags)
                    }
                })?;
                data.into_iter().flatten().collect()
            }};
        }
        Ok(match self.values_per_query {
            1 => read!(1),
            2 => read!(2),
            3 => read!(3),
            4 => read!(4),
            k => panic!("{k} statistics per query are not supported"),
        })
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: no submission using the pool is pending.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
