"""AssignmentTreeBranchBoundService: process algebra, branch-and-bound solver, bus service."""
