# filled by the estimation module work
