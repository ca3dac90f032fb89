"""The one configuration layer: strict pydantic models of every YAML file pcrc reads
(`casestudy`, `cell`, `geometry`, `expect`), `base.load` / `base.validate` with one located
line per problem, `safe_yaml` underneath, and `kinds` for the JSON Schemas. Import the
submodules themselves: this package imports nothing, so `safe_yaml` stays cheap to reach."""
