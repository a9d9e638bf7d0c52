# filled by the hal module work
