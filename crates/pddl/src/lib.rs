//! PDDL and PDDLStream front end, grounding, heuristic search and top-k plans.
