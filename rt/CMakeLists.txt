# filled by the rt module work
