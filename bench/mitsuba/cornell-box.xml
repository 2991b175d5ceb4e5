<?xml version="1.0" encoding="utf-8"?>
<!-- Mitsuba 3 equivalent of lancer's scenes/cornell-box.toml (the classic Cornell box,
     256 x 256, path tracer). Every to_world lists the same steps, in the same order, as the
     TOML; Mitsuba's rectangle ([-1,1]^2 in z = 0, facing +z) and cube ([-1,1]^3) are lancer's.
     Depth: lancer's max_depth counts scattering events (1 = direct light only, paths of two
     segments); Mitsuba's counts path segments (1 = visible emitters only, 2 = direct light), so
     lancer's max_depth = 8 is Mitsuba's max_depth = 9. The default here is 9; compare.py can
     override it ($max_depth). rr_depth = 5 in both (the roulette differs in detail, e.g. Mitsuba
     caps the survival probability at 0.95: that changes the noise, not the expected image). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="max_depth" value="9"/>
    <default name="rr_depth" value="5"/>
    <default name="sampler" value="independent"/>

    <integrator type="path">
        <integer name="max_depth" value="$max_depth"/>
        <integer name="rr_depth" value="$rr_depth"/>
        <boolean name="hide_emitters" value="false"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <string name="fov_axis" value="smaller"/>
        <float name="near_clip" value="0.001"/>
        <float name="far_clip" value="100"/>
        <transform name="to_world">
            <lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="$sampler">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="256"/>
            <integer name="height" value="256"/>
            <rfilter type="box"/>
            <string name="pixel_format" value="rgb"/>
            <string name="component_format" value="float32"/>
        </film>
    </sensor>

    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.725, 0.71, 0.68"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.63, 0.065, 0.05"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.14, 0.45, 0.091"/>
    </bsdf>
    <bsdf type="diffuse" id="light">
        <rgb name="reflectance" value="0.78, 0.78, 0.78"/>
    </bsdf>

    <!-- Floor, ceiling, back wall. -->
    <shape type="rectangle">
        <ref id="white"/>
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <translate value="0, -1, 0"/>
        </transform>
    </shape>
    <shape type="rectangle">
        <ref id="white"/>
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate value="0, 1, 0"/>
        </transform>
    </shape>
    <shape type="rectangle">
        <ref id="white"/>
        <transform name="to_world">
            <translate value="0, 0, -1"/>
        </transform>
    </shape>

    <!-- Left (red) and right (green) walls. -->
    <shape type="rectangle">
        <ref id="red"/>
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate value="-1, 0, 0"/>
        </transform>
    </shape>
    <shape type="rectangle">
        <ref id="green"/>
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate value="1, 0, 0"/>
        </transform>
    </shape>

    <!-- The tall box (back left) and the short box (front right). -->
    <shape type="cube">
        <ref id="white"/>
        <transform name="to_world">
            <scale value="0.3, 0.6, 0.3"/>
            <rotate y="1" angle="17.5"/>
            <translate value="-0.335, -0.4, -0.29"/>
        </transform>
    </shape>
    <shape type="cube">
        <ref id="white"/>
        <transform name="to_world">
            <scale value="0.3, 0.3, 0.3"/>
            <rotate y="1" angle="-17"/>
            <translate value="0.33, -0.7, 0.37"/>
        </transform>
    </shape>

    <!-- The light: 0.47 x 0.38 just under the ceiling, emitting downwards (one-sided). -->
    <shape type="rectangle">
        <ref id="light"/>
        <transform name="to_world">
            <scale value="0.235, 0.19, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 0.99, 0"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="18.387, 13.9873, 6.75357"/>
        </emitter>
    </shape>
</scene>
