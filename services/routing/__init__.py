"""Route planning services: visibility and road planners, aggregator, operating region state."""
