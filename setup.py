"""Build script of the panto_ros ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE_NAME = 'panto_ros'

setup(
    name=PACKAGE_NAME,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE_NAME}']),
        (f'share/{PACKAGE_NAME}', ['package.xml']),
        (f'share/{PACKAGE_NAME}/config', sorted(glob('config/*.yaml'))),
        (f'share/{PACKAGE_NAME}/scenarios', sorted(glob('scenarios/*.yaml'))),
    ],
    install_requires=['setuptools'],
    maintainer='panto_ros maintainers',
    maintainer_email='panto_ros@example.com',
    description=(
        'ROS 2 node suite emulating a pantograph on a rigid overhead contact line '
        '(two-degree-of-freedom impact oscillator, contact monitoring, bags, analysis).'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'simulator = panto_ros.nodes.simulator:main',
            'contact_monitor = panto_ros.nodes.contact_monitor:main',
            'speed_command = panto_ros.nodes.speed_command:main',
            'recorder = panto_ros.nodes.recorder:main',
            'bringup = panto_ros.nodes.bringup:main',
            'panto = panto_ros.cli:main',
        ],
    },
)
