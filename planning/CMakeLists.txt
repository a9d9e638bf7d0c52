# filled by the planning module work
