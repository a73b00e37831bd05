controller: gp
gp_model: model.json
gp: {mode: nn, t_nn_dvy: 10, online: {enabled: true}}
