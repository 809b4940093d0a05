"""How `auto:max_error=E` chooses, without GL of its own: which methods qualify and why (guarantees), what each
costs (cost_model: a frame and its preparation, from calibrated constants), the choice for a whole job
(choice), and the calibration that measures the constants on a GL (calibration). lighteditor.gpu.auto draws
with the pick."""
