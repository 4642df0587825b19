#!/usr/bin/env python3
"""Writes models/test/tiny_yolov8_seg.onnx: a tiny network with YOLOv8-seg's interface and
random (seeded) weights, for the ONNX detector's end-to-end test.

Interface (as an Ultralytics YOLOv8-seg export, scaled down):
  input  "images":  [1, 3, 64, 64] float, RGB in [0, 1]
  output "output0": [1, 4 + 3 classes + 4 masks, 1024 anchors]  (cx, cy, w, h in input pixels;
                    class scores in (0, 1); mask coefficients)
  output "output1": [1, 4 masks, 16, 16] mask prototypes
Classes: cup, table, bowl (see tiny_yolov8_seg.classes.txt).

Needs `pip install onnx numpy`; the generated file is committed, so tests do not need Python.
"""
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

rng = np.random.default_rng(0)
NC, NM, C = 3, 4, 4 + 3 + 4


def conv(name, x, cin, cout, k, stride):
    w = numpy_helper.from_array((rng.standard_normal((cout, cin, k, k)) * 0.3).astype(np.float32), name + "_w")
    b = numpy_helper.from_array(np.zeros(cout, np.float32), name + "_b")
    node = helper.make_node("Conv", [x, name + "_w", name + "_b"], [name], kernel_shape=[k, k],
                            strides=[stride, stride], pads=[k // 2] * 4)
    return node, [w, b]


nodes, inits = [], []
n, i = conv("c1", "images", 3, 8, 3, 2); nodes.append(n); inits += i               # [1,8,32,32]
nodes.append(helper.make_node("Relu", ["c1"], ["r1"]))
n, i = conv("head", "r1", 8, C, 1, 1); nodes.append(n); inits += i                 # [1,11,32,32]
# Boxes: sigmoid * 64 (input pixels); classes: sigmoid; mask coefficients: raw.
nodes.append(helper.make_node("Split", ["head", "split"], ["box", "cls", "coef"], axis=1))
inits.append(numpy_helper.from_array(np.array([4, NC, NM], np.int64), "split"))
nodes.append(helper.make_node("Sigmoid", ["box"], ["box_s"]))
inits.append(numpy_helper.from_array(np.array(64.0, np.float32), "sixty_four"))
nodes.append(helper.make_node("Mul", ["box_s", "sixty_four"], ["box_px"]))
nodes.append(helper.make_node("Sigmoid", ["cls"], ["cls_s"]))
nodes.append(helper.make_node("Concat", ["box_px", "cls_s", "coef"], ["cat"], axis=1))
inits.append(numpy_helper.from_array(np.array([1, C, 1024], np.int64), "shape0"))
nodes.append(helper.make_node("Reshape", ["cat", "shape0"], ["output0"]))
n, i = conv("p1", "r1", 8, NM, 3, 2); nodes.append(n); inits += i                  # [1,4,16,16]
nodes.append(helper.make_node("Identity", ["p1"], ["output1"]))

graph = helper.make_graph(
    nodes, "tiny_yolov8_seg",
    [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
    [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, C, 1024]),
     helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, 16, 16])],
    inits)
model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
model.ir_version = 8
onnx.checker.check_model(model)
onnx.save(model, "models/test/tiny_yolov8_seg.onnx")
open("models/test/tiny_yolov8_seg.classes.txt", "w").write("cup\ntable\nbowl\n")
print("wrote models/test/tiny_yolov8_seg.onnx")
