"""`engine batch`: many runs of scenes (a sweep of `--set` values, a list of jobs, or a
folder of scene tests) on a pool of local processes or on a Ray cluster, each run exactly
as `engine run --no-render` would make it, with one JSON result line a job."""
