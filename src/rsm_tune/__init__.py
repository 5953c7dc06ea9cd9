"""rsm-tune: tune path planners by response surface methodology."""
