//! How much of the machine's CPU time the hypervisor held back while a campaign ran.
//!
//! On a virtual machine the host may run other guests on this guest's CPUs. Linux counts
//! the time a virtual CPU was ready to run but not running as *steal*, in the aggregate
//! `cpu` line of `/proc/stat`. A campaign's wall-clock time on such a machine depends on
//! the host as much as on cfbs. With 40 % steal, two cores do the work of 1.2. So a timed
//! campaign says how much was stolen (docs/PERFORMANCE.md). Steal is only the part of a
//! host's load that the guest can see: other guests also slow it through shared caches,
//! memory and hyperthread siblings, with no steal counted.

/// The aggregate CPU counters of `/proc/stat`, in clock ticks summed over the CPUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CpuTicks {
    /// Time the CPUs ran or were ready to run: user, nice, system, irq, softirq and steal.
    pub demand: u64,
    /// Of it, time the hypervisor ran something else.
    pub steal: u64,
}

impl CpuTicks {
    /// The counters now; `None` where `/proc/stat` cannot be read or parsed (not Linux, a
    /// kernel too old to count steal, a sandbox without `/proc`).
    pub fn now() -> Option<Self> {
        Self::parse(&std::fs::read_to_string("/proc/stat").ok()?)
    }

    /// The counters of `/proc/stat`'s text: its `cpu` line's fields `user nice system idle
    /// iowait irq softirq steal`, of which idle and iowait are not demand.
    pub fn parse(text: &str) -> Option<Self> {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some("cpu"))?;
        let fields: Vec<u64> = line
            .split_whitespace()
            .skip(1)
            .take(8)
            .map(|f| f.parse().ok())
            .collect::<Option<_>>()?;
        let [user, nice, system, _idle, _iowait, irq, softirq, steal] = fields.try_into().ok()?;
        let demand = [user, nice, system, irq, softirq, steal]
            .into_iter()
            .try_fold(0u64, u64::checked_add)?;
        Some(CpuTicks { demand, steal })
    }

    /// The share of the CPU time demanded since `earlier` that was stolen, in `[0, 1]`;
    /// `None` if nothing was demanded or the counters went backwards (a different machine
    /// or a reset: no share to give).
    pub fn steal_since(&self, earlier: &CpuTicks) -> Option<f64> {
        let demand = self.demand.checked_sub(earlier.demand)?;
        let steal = self.steal.checked_sub(earlier.steal)?;
        (demand > 0 && steal <= demand).then(|| steal as f64 / demand as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STAT: &str = "cpu  3332012 0 278086 1365416 10112 0 1936 211906 0 0\n\
                        cpu0 1666006 0 139043 682708 5056 0 968 105953 0 0\n\
                        intr 1 2 3\n";

    #[test]
    fn the_aggregate_line_gives_demand_and_steal() {
        let t = CpuTicks::parse(STAT).expect("parses");
        assert_eq!(t.steal, 211_906);
        assert_eq!(t.demand, 3_332_012 + 278_086 + 1_936 + 211_906);
    }

    #[test]
    fn the_share_is_steal_over_demand_between_two_readings() {
        let a = CpuTicks { demand: 1000, steal: 100 };
        let b = CpuTicks { demand: 3000, steal: 900 };
        assert_eq!(b.steal_since(&a), Some(0.4));
        assert_eq!(a.steal_since(&a), None, "nothing demanded");
        assert_eq!(a.steal_since(&b), None, "counters went backwards");
        let odd = CpuTicks { demand: 3000, steal: 2200 };
        assert_eq!(odd.steal_since(&a), None, "more stolen than demanded");
    }

    #[test]
    fn text_that_is_not_proc_stat_gives_none() {
        for text in [
            "",
            "intr 1 2 3",
            "cpu 1 2 3",
            "cpu 1 2 3 4 5 6 7 x",
            "cpu -1 2 3 4 5 6 7 8",
            "cpu0 1 2 3 4 5 6 7 8",
            "cpu 18446744073709551615 1 0 0 0 0 0 0",
        ] {
            assert_eq!(CpuTicks::parse(text), None, "{text:?}");
        }
    }
}
