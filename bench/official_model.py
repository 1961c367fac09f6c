"""The official MonoLSS model and its test-time steps, from a checkout of github.com/Traffic-X/MonoLSS
(read from there, never copied here), for the benchmarks that compare with it. Needs Debian's
python3-torch, python3-torchvision, python3-opencv, python3-pil and python3-numpy
(scripts/install-deps --official-bench)."""
import sys

# The modules the official code imports (torchvision for RoI align, OpenCV in its decoding
# helpers), checked first so that a machine without them is told what to install.
_DEBIAN_PACKAGES = {'numpy': 'python3-numpy', 'torch': 'python3-torch', 'PIL': 'python3-pil',
                    'torchvision': 'python3-torchvision', 'cv2': 'python3-opencv'}
try:
    import cv2  # noqa: F401
    import numpy as np
    import torch
    import torchvision  # noqa: F401
    from PIL import Image
except ModuleNotFoundError as missing:
    print(f"Python module '{missing.name}' not found: the official MonoLSS code needs Debian's "
          f"{_DEBIAN_PACKAGES.get(missing.name, missing.name)} (scripts/install-deps --official-bench "
          f"installs them all); run with /usr/bin/python3, not another interpreter", file=sys.stderr)
    sys.exit(2)

CLASS_MEAN_SIZE = np.array([[1.76255119, 0.66068622, 0.84422524],
                            [1.52563191462, 1.62856739989, 3.88311640418],
                            [1.73698127, 0.59706367, 1.76282397]], dtype=np.float32)
CLASS_NAMES = ['Pedestrian', 'Car', 'Cyclist']
RESOLUTION = np.array([1280, 384])  # W, H
DOWNSAMPLE = 4


class Official:
    """The official network with a checkpoint loaded, in eval mode, and the official helpers."""

    def __init__(self, checkout, weights, threads):
        sys.path.insert(0, checkout)
        from lib.backbones import dla
        dla.DLA.load_pretrained_model = lambda self, *a, **k: None  # ImageNet weights: replaced below
        from lib.models.MonoLSS import MonoLSS
        from lib.helpers import decode_helper
        from lib.datasets import kitti_utils
        self.decode_helper, self.kitti_utils = decode_helper, kitti_utils
        torch.set_num_threads(threads)
        self.model = MonoLSS(backbone='dla34', neck='DLAUp', mean_size=CLASS_MEAN_SIZE)
        checkpoint = torch.load(weights, map_location='cpu')
        self.model.load_state_dict(checkpoint.get('model_state', checkpoint))
        self.model.eval()

    def frame(self, image_path, calib_path):
        """The official tester's input for one image (lib/datasets/kitti.py without augmentation: the
        whole image is the crop, PIL's bilinear affine into 1280x384, ImageNet normalisation)."""
        img = Image.open(image_path).convert('RGB')
        img_size = np.array(img.size)
        center, crop_size = img_size / 2, img_size
        _, trans_inv = self.kitti_utils.get_affine_transform(center, crop_size, 0, RESOLUTION, inv=1)
        img = img.transform(tuple(RESOLUTION.tolist()), method=Image.AFFINE,
                            data=tuple(trans_inv.reshape(-1).tolist()), resample=Image.BILINEAR)
        x = (np.array(img).astype(np.float32) / 255.0 - np.array([0.485, 0.456, 0.406], dtype=np.float32)) / \
            np.array([0.229, 0.224, 0.225], dtype=np.float32)
        inputs = torch.from_numpy(x.transpose(2, 0, 1)[None].copy())
        coord_ranges = torch.from_numpy(np.array([[center - crop_size / 2, center + crop_size / 2]], dtype=np.float32))
        calib = self.kitti_utils.Calibration(calib_path)
        calibs = torch.from_numpy(calib.P2[None].astype(np.float32))
        info = {'img_id': np.array([0]), 'img_size': img_size[None],
                'bbox_downsample_ratio': (img_size / (RESOLUTION // DOWNSAMPLE))[None]}
        return inputs, coord_ranges, calibs, calib, info

    def forward(self, inputs, coord_ranges, calibs):
        return self.model(inputs, coord_ranges, calibs, K=50, mode='test')

    def detect(self, frame, threshold, forward=None):
        """The official test: forward with its RoI stage (K=50), extraction, decoding at `threshold`.
        Rows of [class id, alpha, x1, y1, x2, y2, h, w, l, x, y, z, ry, score]."""
        inputs, coord_ranges, calibs, calib, info = frame
        with torch.no_grad():
            outputs = (forward or self.forward)(inputs, coord_ranges, calibs)
            dets = self.decode_helper.extract_dets_from_outputs(outputs=outputs, K=50).numpy()
        return self.decode_helper.decode_detections(dets=dets, info=info, calibs=[calib],
                                                    cls_mean_size=CLASS_MEAN_SIZE.copy(), threshold=threshold)[0]
