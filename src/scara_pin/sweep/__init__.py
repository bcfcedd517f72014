"""Layer 7, sweep: parameter sweeps over batched rollouts (spec, variables, store, runner) and gain tuning."""
