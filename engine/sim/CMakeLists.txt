bsvr_module(NAME bsvr_sim DEPS bsvr_core bsvr_io bsvr_render)
